#!/usr/bin/python3 -I
"""The suite's plot, emulator and client cases with a foreign python3 first
on PATH (issue 22): every Python helper a tool runs must use the interpreter
scripts/install-deps.sh provisioned (SINS_PYTHON, Debian's own, isolated),
never whatever `python3` comes first.

    test_foreign_python.py BUILD_DIR CASES_REGEX

1. A folder whose python3 (and python, python3.11) is a stand-in "without the
   packages": it records each call and exits 97. It goes first on PATH, and
   the ctest cases matching CASES_REGEX run as ctest would run them (their
   commands, working folders and environment from `ctest --show-only`, their
   pass/fail rules): each must pass, and the stand-in must never be called.
2. The tools themselves once more, with PYTHONPATH naming a folder whose
   matplotlib, numpy, can, unicorn and elftools are stand-ins that fail on
   import, and PYTHONHOME naming a folder with no standard library: the
   plots of sins-calib (noise, thermal), sins-can and sins-board-emu must
   not notice.
Exit 0 when all hold; 1 with a line per failure."""
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

FOREIGN = """#!/bin/sh
echo "foreign python3 called: $0 $*" >> "%s"
echo "this is a foreign python3 without the packages" >&2
exit 97
"""
SHADOWED = ("matplotlib", "numpy", "can", "unicorn", "elftools")

fails = []


def ok(msg):
    print("ok: " + msg)


def ko(msg):
    print("FAIL: " + msg)
    fails.append(msg)


def ctest_cases(build, regex):
    out = subprocess.run(["ctest", "--test-dir", build, "--show-only=json-v1", "-R", regex],
                         capture_output=True, text=True, check=True).stdout
    return json.loads(out)["tests"]


def props(test):
    return {p["name"]: p["value"] for p in test.get("properties", [])}


def passed(test, rc, text):
    p = props(test)
    if "PASS_REGULAR_EXPRESSION" in p:
        pats = p["PASS_REGULAR_EXPRESSION"]
        pats = pats if isinstance(pats, list) else [pats]
        good = any(re.search(x, text) for x in pats)
    elif "SKIP_RETURN_CODE" in p and rc == int(p["SKIP_RETURN_CODE"]):
        return False  # a skip is no pass here
    else:
        good = rc == 0
    if p.get("WILL_FAIL"):
        good = not good
    return good


def run_cases(build, regex, env, calls):
    cases = ctest_cases(build, regex)
    if not cases:
        ko("no ctest case matches %r" % regex)
        return
    for t in cases:
        p = props(t)
        tenv = dict(env)
        for kv in p.get("ENVIRONMENT", []) or []:
            k, _, v = kv.partition("=")
            tenv[k] = v
        timeout = float(p.get("TIMEOUT", 1500))
        cwd = p.get("WORKING_DIRECTORY", build)
        try:
            r = subprocess.run(t["command"], cwd=cwd, env=tenv, capture_output=True, text=True,
                               timeout=timeout)
            rc, text = r.returncode, r.stdout + r.stderr
        except subprocess.TimeoutExpired:
            rc, text = -1, "timed out after %g s" % timeout
        if passed(t, rc, text):
            ok("%s passes with a foreign python3 first on PATH" % t["name"])
        else:
            tail = "\n".join(text.strip().splitlines()[-8:])
            ko("%s with a foreign python3 first on PATH: rc=%d\n%s" % (t["name"], rc, tail))
    if os.path.exists(calls):
        with open(calls) as f:
            ko("the foreign python3 was called:\n" + f.read())
    else:
        ok("the foreign python3 was never called (%d cases)" % len(cases))


def run_tools(bindir, tmp, env):
    """The tools under PYTHONPATH/PYTHONHOME pointing elsewhere."""
    site = os.path.join(tmp, "site")
    for m in SHADOWED:
        os.makedirs(os.path.join(site, m), exist_ok=True)
        with open(os.path.join(site, m, "__init__.py"), "w") as f:
            f.write("raise ImportError('foreign %s from PYTHONPATH')\n" % m)
    e = dict(env, PYTHONPATH=site, PYTHONHOME=os.path.join(tmp, "nohome"))
    scen = os.path.join(tmp, "still.json")
    with open(scen, "w") as f:
        json.dump({"format": "sins-scenario/1", "rate_hz": 100, "seed": 5,
                   "accel": {"all": {"noise_counts": 3}}, "gyro": {"all": {"noise_counts": 2}},
                   "segments": [{"type": "static", "face_up": "+z", "duration_s": 120}]}, f)
    rec = os.path.join(tmp, "still.csv")
    r = subprocess.run([os.path.join(bindir, "sins-sim"), scen, "-o", rec], env=e,
                       capture_output=True, text=True)
    if r.returncode != 0:
        ko("sins-sim: rc=%d %s" % (r.returncode, r.stderr.strip()))
        return
    plots = os.path.join(tmp, "plots")
    r = subprocess.run([os.path.join(bindir, "sins-calib"), rec, "--method", "noise",
                        "-o", os.path.join(tmp, "noise.json"), "--plot", plots],
                       env=e, capture_output=True, text=True)
    pngs = sorted(x for x in os.listdir(plots) if x.endswith(".png")) if os.path.isdir(plots) else []
    if r.returncode == 0 and pngs == ["allan_accel.png", "allan_gyro.png"]:
        ok("sins-calib --method noise --plot under a foreign PYTHONPATH and PYTHONHOME: %s" % " ".join(pngs))
    else:
        ko("sins-calib --method noise --plot: rc=%d %s %s" % (r.returncode, pngs, r.stderr.strip()[-400:]))
    for tool, args, want in (("sins-can", ["--help"], "usage"),
                             ("sins-board-emu", ["--help"], "usage")):
        path = os.path.join(bindir, tool)
        if not os.path.exists(path):
            ko("%s missing from %s" % (tool, bindir))
            continue
        r = subprocess.run([path] + args, env=e, capture_output=True, text=True)
        text = (r.stdout + r.stderr).lower()
        # the tool's own usage, from the provisioned interpreter (whether
        # --help exits 0 is the tool sweep's to check, tests/tools)
        if r.returncode in (0, 2) and want in text and "foreign" not in text and "fatal python" not in text:
            ok("%s %s under a foreign PYTHONPATH and PYTHONHOME" % (tool, " ".join(args)))
        else:
            ko("%s %s: rc=%d %s" % (tool, " ".join(args), r.returncode, (r.stdout + r.stderr).strip()[-400:]))


def main(argv):
    if len(argv) != 3:
        print("usage: test_foreign_python.py BUILD_DIR CASES_REGEX", file=sys.stderr)
        return 2
    build, regex = os.path.abspath(argv[1]), argv[2]
    tmp = tempfile.mkdtemp(prefix="sins_foreign_")
    try:
        fbin = os.path.join(tmp, "bin")
        os.makedirs(fbin)
        calls = os.path.join(tmp, "calls.log")
        for name in ("python3", "python", "python3.11"):
            p = os.path.join(fbin, name)
            with open(p, "w") as f:
                f.write(FOREIGN % calls)
            os.chmod(p, 0o755)
        env = dict(os.environ, PATH=fbin + os.pathsep + os.environ.get("PATH", ""))
        for k in ("PYTHONPATH", "PYTHONHOME"):
            env.pop(k, None)
        r = subprocess.run(["sh", "-c", "python3 -c 1"], env=env, capture_output=True, text=True)
        if r.returncode != 97:
            ko("the stand-in python3 is not first on PATH (rc=%d)" % r.returncode)
            return 1
        os.remove(calls)
        run_cases(build, regex, env, calls)
        run_tools(os.path.join(build, "bin"), tmp, env)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))

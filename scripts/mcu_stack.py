#!/usr/bin/python3
"""Worst-case stack of an MCU image from GCC's -fstack-usage (.su) and
-fcallgraph-info=su (.ci) files, completed from the image's disassembly for
library functions that have neither (libgcc, newlib).

  mcu_stack.py --elf ELF --objs DIR... --root FUNC [--root ...] [--isr FUNC ...]
               [--indirect CALLER=TARGET ...] [--frame BYTES] [--budget NAME=BYTES ...]

Reports, for each root, the deepest call chain and its bytes; for the
image: the deepest root + the deepest interrupt handler + one exception
frame (--frame, default 108: the FP extended frame of 26 words + alignment;
all interrupts share one priority, so they do not nest). Indirect calls
(function pointers) must be listed with --indirect, or the script fails;
so does recursion and any 'dynamic' frame. Exit 0 when every budget holds,
1 when one is exceeded, 2 on bad input.
"""
import argparse
import glob
import os
import re
import subprocess
import sys


def die(msg):
    print("mcu_stack: " + msg, file=sys.stderr)
    sys.exit(2)


def parse_ci(paths):
    frames, edges, calls_ind = {}, {}, set()
    node_re = re.compile(r'node: \{ title: "([^"]+)" label: "([^"]*)"')
    edge_re = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')
    for p in paths:
        with open(p) as f:
            for line in f:
                m = node_re.match(line)
                if m:
                    title, label = m.groups()
                    s = re.search(r'\\n(\d+) bytes \((\w+)\)', label)
                    if s:
                        if s.group(2) not in ("static", "bounded"):
                            die("%s: %s has a %s frame" % (p, title, s.group(2)))
                        frames[title] = int(s.group(1))
                    continue
                m = edge_re.match(line)
                if m:
                    a, b = m.groups()
                    if b == "__indirect_call":
                        calls_ind.add(a)
                    else:
                        edges.setdefault(a, set()).add(b)
    return frames, edges, calls_ind


def short(title):
    return title.rsplit(":", 1)[-1]


def parse_disasm(elf):
    """Per function in the ELF: frame bytes from its prologue and bl targets."""
    out = subprocess.run(["arm-none-eabi-objdump", "-d", "--no-show-raw-insn", elf],
                         capture_output=True, text=True, check=True).stdout
    funcs, cur = {}, None
    for line in out.splitlines():
        m = re.match(r'^[0-9a-f]+ <([^>]+)>:', line)
        if m:
            cur = m.group(1)
            funcs[cur] = {"frame": 0, "calls": set(), "n": 0}
            continue
        if cur is None or not line.startswith(" "):
            continue
        parts = line.split("\t")
        if len(parts) < 2:
            continue
        mn = parts[1].strip()
        ops = parts[2] if len(parts) > 2 else ""
        fn = funcs[cur]
        fn["n"] += 1
        if mn.startswith("push") or (mn.startswith("stmdb") and "sp!" in ops):
            fn["frame"] += 4 * len(re.findall(r'r\d+|lr|ip|fp|sl', ops.split("{")[-1]))
        elif mn.startswith("vpush"):
            regs = re.findall(r'd(\d+)', ops)
            if len(regs) == 2:
                fn["frame"] += 8 * (int(regs[1]) - int(regs[0]) + 1)
            else:
                fn["frame"] += 8 * max(1, len(regs))
        elif mn.startswith("sub") and ops.startswith("sp") and "#" in ops and fn["n"] < 8:
            fn["frame"] += int(ops.split("#")[-1].split()[0], 0)
        elif mn in ("bl", "b.w", "b") and "<" in ops:
            tgt = ops.split("<")[1].split(">")[0]
            if "+" not in tgt and tgt != cur:
                fn["calls"].add(tgt)
    return funcs


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--elf", required=True)
    ap.add_argument("--objs", nargs="+", required=True)
    ap.add_argument("--root", action="append", required=True)
    ap.add_argument("--isr", action="append", default=[])
    ap.add_argument("--indirect", action="append", default=[])
    ap.add_argument("--frame", type=int, default=108)
    ap.add_argument("--budget", action="append", default=[])
    a = ap.parse_args()

    cis = []
    for d in a.objs:
        cis += glob.glob(os.path.join(d, "**", "*.ci"), recursive=True)
    if not cis:
        die("no .ci files under " + " ".join(a.objs))
    frames, edges, calls_ind = parse_ci(cis)
    dis = parse_disasm(a.elf)
    linked = set(dis)
    by_short = {}
    for t in frames:
        by_short.setdefault(short(t), []).append(t)

    indirect = {}
    for spec in a.indirect:
        c, _, t = spec.partition("=")
        indirect.setdefault(c, set()).add(t)

    def resolve(name, src_file):
        """A callee title: the static one of the same file, else the global."""
        if name in frames:
            return name
        cand = by_short.get(name, [])
        same = [t for t in cand if src_file and t.startswith(src_file + ":")]
        if same:
            return same[0]
        if len(cand) == 1:
            return cand[0]
        return "lib:" + name

    def callees(node):
        if node.startswith("lib:"):
            return ["lib:" + c for c in sorted(dis.get(node[4:], {}).get("calls", ()))]
        src = node.rsplit(":", 1)[0] if ":" in node else None
        out = [resolve(c, src) for c in sorted(edges.get(node, ()))]
        if node in calls_ind or short(node) in calls_ind:
            tg = indirect.get(short(node))
            if not tg:
                die("indirect call in %s: name its targets with --indirect %s=FUNC"
                    % (short(node), short(node)))
            out += [resolve(t, None) for t in sorted(tg)]
        return out

    def frame(node):
        if node.startswith("lib:"):
            f = dis.get(node[4:])
            if f is None:
                die("%s is neither compiled with -fstack-usage nor in the image" % node[4:])
            return f["frame"]
        return frames[node]

    memo, libs_used = {}, set()

    def worst(node, stack):
        if node in stack:
            die("recursion: " + " -> ".join(short(s) for s in stack + [node]))
        if node in memo:
            return memo[node]
        if node.startswith("lib:"):
            libs_used.add(node[4:])
            if node[4:] not in linked:
                memo[node] = (0, [node])  # not linked (gc'ed or inlined away)
                return memo[node]
        best = (0, [])
        for c in callees(node):
            r = worst(c, stack + [node])
            if r[0] > best[0]:
                best = r
        res = (frame(node) + best[0], [node] + best[1])
        memo[node] = res
        return res

    def fmt_path(p):
        return " -> ".join("%s(%d)" % (short(n), frame(n)) for n in p)

    results = {}
    for r in a.root + a.isr:
        t = resolve(r, None)
        if t.startswith("lib:") and r not in linked:
            die("root %s not found" % r)
        results[r] = worst(t, [])
    for r in a.root:
        print("stack %-22s %5d bytes  %s" % (r, results[r][0], fmt_path(results[r][1])))
    isr_max = max([results[i][0] for i in a.isr], default=0)
    for i in a.isr:
        print("  isr %-22s %5d bytes" % (i, results[i][0]))
    root_max = max(results[r][0] for r in a.root)
    image = root_max + isr_max + a.frame
    print("stack image (deepest root %d + deepest isr %d + exception frame %d) = %d bytes"
          % (root_max, isr_max, a.frame, image))
    if libs_used:
        print("  library functions sized from the disassembly: " +
              ", ".join(sorted(l for l in libs_used if l in linked)))
    status = 0
    for b in a.budget:
        name, _, val = b.partition("=")
        got = image if name == "image" else results.get(name, (None,))[0]
        if got is None:
            die("budget for unknown root " + name)
        ok = got <= int(val)
        print("budget stack %s: %d <= %s %s" % (name, got, val, "ok" if ok else "EXCEEDED"))
        status |= 0 if ok else 1
    return status


if __name__ == "__main__":
    sys.exit(main())

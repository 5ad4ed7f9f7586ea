#!/usr/bin/python3
"""Instructions per sample of the firmware's sample path, counted on QEMU's
emulated Cortex-M4 (mps2-an386), and their mix.

  mcu_icount.py ELF REC.csv [CAL.txt] [--f32] [--mix] [--by-function] [--exclude=F,G]

Runs sins-qemu.elf in its --count mode (app_step, or app_step_f32 with
--f32, called once per recording row) under
  -singlestep -d exec,nochain -dfilter RANGES
where RANGES are the address ranges of the entry function and of every
function it reaches (direct calls from the disassembly, plus the sensor
read operation called through the ops table), except hal_output (the row
sink of the test image; on the board it is empty). Each log line is one
executed instruction. QEMU does not model cycles: these are instruction
counts; docs/performance.md turns the mix into a cycle estimate.
Prints 'instructions/sample N' and with --mix the classes. Exit 2 on error.
"""
import os
import re
import subprocess
import sys
import tempfile

EXCLUDE = {"hal_output", "hal_output_interval"}
# The sensor operations reached through the ops table: the shared recording
# source's (host-sim/ports/rec_source.c) in the QEMU image.
_OPS = ["rec_source_read", "rec_source_read_quad"]
INDIRECT = {"app_read_quad": _OPS, "app_read": _OPS, "app_step": _OPS, "app_step_f32": _OPS}


def die(msg):
    print("mcu_icount: " + msg, file=sys.stderr)
    sys.exit(2)


def disasm(elf):
    out = subprocess.run(["arm-none-eabi-objdump", "-d", "--no-show-raw-insn", elf],
                         capture_output=True, text=True, check=True).stdout
    funcs, insn, cur = {}, {}, None
    for line in out.splitlines():
        m = re.match(r'^([0-9a-f]+) <([^>]+)>:', line)
        if m:
            cur = m.group(2)
            funcs[cur] = {"start": int(m.group(1), 16), "end": int(m.group(1), 16), "calls": set()}
            continue
        m = re.match(r'^\s+([0-9a-f]+):\t(\S+)\s*(.*)$', line)
        if m and cur:
            a = int(m.group(1), 16)
            mn, ops = m.group(2), m.group(3)
            insn[a] = (mn, ops)
            funcs[cur]["end"] = a + 4
            if mn.startswith("bl") and "<" in ops:
                tgt = ops.split("<")[1].split(">")[0]
                if "+" not in tgt:
                    funcs[cur]["calls"].add(tgt)
    return funcs, insn


def closure(funcs, entry):
    seen, todo = set(), [entry]
    while todo:
        f = todo.pop()
        if f in seen or f in EXCLUDE or f not in funcs:
            continue
        seen.add(f)
        todo += list(funcs[f]["calls"]) + INDIRECT.get(f, [])
    return seen


def classify(mn):
    m = mn.split(".")[0]
    if m in ("pop", "ldmia", "ldm") or m == "pop":
        return "load-multiple"
    if m in ("push", "stmdb", "stmia", "stm"):
        return "store-multiple"
    if m.startswith("ldr") or m in ("vldr", "vldmia", "vpop", "ldrd"):
        return "load"
    if m.startswith("str") or m in ("vstr", "vstmia", "vpush", "strd"):
        return "store"
    if m in ("smlal", "umlal", "smull", "umull", "mla", "mls", "vmla", "vfma", "vmls"):
        return "multiply-accumulate"
    if m in ("mul", "muls", "vmul", "sdiv", "udiv"):
        return "multiply/divide"
    if m in ("b", "bl", "blx", "bx", "cbz", "cbnz") or (m.startswith("b") and len(m) <= 3 and
                                                        m not in ("bic", "bfi", "bfc")):
        return "branch"
    if m.startswith("it"):
        return "it"
    if m.startswith("v"):
        return "fp-other"
    return "alu"


def cycles(pcs, insn):
    """Cortex-M4 cycles of the executed trace at zero wait states (Cortex-M4
    TRM r0p1, 3.3): ALU, multiply and SMLAL/UMLAL 1; LDR/STR 2, or 1 when
    pipelined behind another load/store; LDM/STM/PUSH/POP 1+N; taken branch
    1+P with P = 2 (pipeline refill); UDIV/SDIV 12 (worst); VLDR/VSTR 2;
    other FP 1 (VDIV 14). IT instructions counted 1 (not folded)."""
    total = 0
    prev_mem = False
    for i, pc in enumerate(pcs):
        mn, ops = insn.get(pc, ("?", ""))
        c = classify(mn)
        m = mn.split(".")[0]
        nxt = pcs[i + 1] if i + 1 < len(pcs) else None
        taken = nxt is not None and (nxt < pc or nxt > pc + 4)
        cyc = 1
        if c in ("load", "store"):
            cyc = 1 if prev_mem else 2
            if m in ("ldrd", "strd"):
                cyc += 1
        elif c in ("load-multiple", "store-multiple"):
            cyc = 1 + max(1, len(re.findall(r'r\d+|lr|pc|ip|fp|sl', ops)))
            if "pc" in ops:
                cyc += 2
        elif m in ("udiv", "sdiv"):
            cyc = 12
        elif m in ("vdiv",):
            cyc = 14
        elif c == "branch" and taken:
            cyc = 3
        total += cyc
        prev_mem = c in ("load", "store")
    return total


def main():
    for a in sys.argv[1:]:
        if a.startswith("--exclude="):
            EXCLUDE.update(x for x in a.split("=", 1)[1].split(",") if x)
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    f32 = "--f32" in sys.argv
    mix = "--mix" in sys.argv
    if len(args) not in (2, 3):
        die("usage: mcu_icount.py ELF REC.csv [CAL.txt] [--f32] [--mix]")
    elf, rec = os.path.abspath(args[0]), os.path.abspath(args[1])
    cal = os.path.abspath(args[2]) if len(args) == 3 else None
    funcs, insn = disasm(elf)
    entry = "app_step_f32" if f32 else "app_step"
    if entry not in funcs:
        die(entry + " not in " + elf)
    fs = sorted(closure(funcs, entry))
    # The callers of the entry are traced too: their instructions delimit
    # each call, so that closure functions run outside a sample (the
    # calibration loaded at start-up) are not counted.
    callers = sorted(f for f in funcs if entry in funcs[f]["calls"] and f not in fs)
    caller_pcs = set()
    for f in callers:
        caller_pcs.update(range(funcs[f]["start"], funcs[f]["end"]))
    entry_pc = funcs[entry]["start"]
    ranges = ",".join("0x%x+0x%x" % (funcs[f]["start"], funcs[f]["end"] - funcs[f]["start"])
                      for f in fs + callers)
    with open(rec) as f:
        rows = sum(1 for l in f if l.strip() and not l.startswith("#")) - 1
    with tempfile.TemporaryDirectory() as tmp:
        os.symlink(rec, os.path.join(tmp, "in.csv"))
        app = "--count-f32" if f32 else "--count"
        append = app + " in.csv" + (" cal.txt" if cal else "")
        if cal:
            os.symlink(cal, os.path.join(tmp, "cal.txt"))
        log = os.path.join(tmp, "exec.log")
        cmd = ["timeout", "300", "qemu-system-arm", "-M", "mps2-an386", "-nographic",
               "-monitor", "none", "-serial", "none",
               "-semihosting-config", "enable=on,target=native", "-singlestep",
               "-d", "exec,nochain", "-dfilter", ranges, "-D", log, "-kernel", elf,
               "-append", append]
        r = subprocess.run(cmd, cwd=tmp, capture_output=True, text=True)
        if r.returncode != 0:
            die("qemu failed (%d): %s" % (r.returncode, r.stderr.strip()))
        pcs = []
        inside = False
        pat = re.compile(r'^Trace \d+: \S+ \[[0-9a-f]+/([0-9a-f]+)/')
        with open(log) as f:
            for line in f:
                m = pat.match(line)
                if m:
                    pc = int(m.group(1), 16)
                    if pc == entry_pc:
                        inside = True
                    elif pc in caller_pcs:
                        inside = False
                    if inside:
                        pcs.append(pc)
    if rows <= 0 or not pcs:
        die("nothing counted")
    n = len(pcs) / rows
    print("%s instructions/sample %.1f (%d rows; functions: %s)"
          % ("float32" if f32 else "fixed", n, rows, " ".join(fs)))
    if "--by-function" in sys.argv:
        starts = sorted((funcs[f]["start"], f) for f in fs)
        per = {}
        for pc in pcs:
            name = "?"
            for st, f in starts:
                if st <= pc < funcs[f]["end"]:
                    name = f
                    break
            per[name] = per.get(name, 0) + 1
        for name, c in sorted(per.items(), key=lambda x: -x[1]):
            print("function %-20s %7.1f" % (name, c / rows))
    if mix:
        cls = {}
        taken = 0
        lines_nonseq = lines_seq = 0
        for i, pc in enumerate(pcs):
            mn, ops = insn.get(pc, ("?", ""))
            c = classify(mn)
            if c == "load-multiple" and "pc" in ops:
                taken += 1
            cls[c] = cls.get(c, 0) + 1
            if i > 0:
                prev = pcs[i - 1]
                if pc < prev or pc > prev + 4:
                    taken += 1
                    lines_nonseq += 1
                elif pc // 16 != prev // 16:
                    lines_seq += 1
        for c in sorted(cls):
            print("mix %-20s %7.1f" % (c, cls[c] / rows))
        print("mix %-20s %7.1f" % ("taken-branches", taken / rows))
        print("mix %-20s %7.1f" % ("flash-lines-seq", lines_seq / rows))
        print("mix %-20s %7.1f" % ("flash-lines-nonseq", lines_nonseq / rows))
        code = sum(funcs[f]["end"] - funcs[f]["start"] for f in fs)
        print("mix %-20s %7d" % ("code-bytes", code))
        base = cycles(pcs, insn) / rows
        ns, sq = lines_nonseq / rows, lines_seq / rows
        print("cycles 0ws (or 5ws, ART hit) %7.0f" % base)
        print("cycles 5ws, prefetch, no cache %7.0f  (+5 per non-sequential fetch)" % (base + 5 * ns))
        print("cycles 5ws, no prefetch, no cache %7.0f  (+5 per 16-byte line)" % (base + 5 * (ns + sq)))
    return 0


if __name__ == "__main__":
    sys.exit(main())

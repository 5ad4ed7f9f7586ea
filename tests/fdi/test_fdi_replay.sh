#!/usr/bin/env bash
# FDI end to end through sins-replay (app_step, the simulation HAL): a
# diagonal accelerometer that sticks is isolated with its kind, the output is
# reconfigured (bit 12), its residual is no longer printed, |a| stays g; the
# fault-free rows before carry no flag.   test_fdi_replay.sh BIN_DIR DATA_DIR
set -uo pipefail
bin=$1/sins-replay
cal=$2/demo_poses.cal.json
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
/usr/bin/python3 - "$cal" "$tmp/rec.csv" <<'PY'
import json, math, random, sys
c = json.load(open(sys.argv[1])); random.seed(5)
def rows(q):
    return [q["K"][0], q["K"][1], q["K"][2], q["Kp"]]
ua, ug = rows(c["accel"]), rows(c["gyro"])
f = [0.0, 0.0, 9.80665]
with open(sys.argv[2], "w") as o:
    o.write("# sins-recording v1\n# rate_hz=200\n# accel_lsb_per_g=4096\n# gyro_lsb_per_dps=16.4\n")
    o.write("t_us,ax,ay,az,a0,gx,gy,gz,g0\n")
    held = None
    for n in range(2000):
        a = [round(c["accel"]["scale"][j] * sum(u * v for u, v in zip(ua[j], f)) + c["accel"]["bias"][j]
                   + random.gauss(0, 3.0)) for j in range(4)]
        g = [round(c["gyro"]["bias"][j] + random.gauss(0, 2.5)) for j in range(4)]
        if n >= 1000:
            held = a[3] if held is None else held
            a[3] = held
        o.write(",".join(str(v) for v in [n * 5000] + a + g) + "\n")
PY
"$bin" --cal "$cal" "$tmp/rec.csv" -o "$tmp/out.csv" || { echo "FAIL replay"; exit 1; }
/usr/bin/python3 - "$tmp/out.csv" <<'PY'
import sys, math
rows = [l.rstrip("\n").split(",") for l in open(sys.argv[1])][1:]
bad = []
pre = [r for r in rows[:1000]]
if any(r[9] != "0x00000000" for r in pre): bad.append("fault-free rows flagged")
post = rows[1100:]
want = (1 << 7) | (1 << 12) | (1 << 22)   # accel 0 isolated, reconfigured, kind STUCK
if not all((int(r[9], 16) & want) == want for r in post): bad.append("not isolated/reconfigured: " + post[0][9])
if not all(r[7] == "" for r in post): bad.append("residual still printed")
if any(abs(math.sqrt(sum(float(x) ** 2 for x in r[1:4])) - 9.80665) > 0.05 for r in post): bad.append("|a| off")
first = next((i for i, r in enumerate(rows) if int(r[9], 16) & (1 << 7)), None)
if first is None or first - 1000 > 100: bad.append("isolated late: %s" % first)
print("FAIL " + "; ".join(bad) if bad else "ok   stuck diagonal accel isolated at row %d, reconfigured, ra empty" % first)
sys.exit(1 if bad else 0)
PY

#!/usr/bin/env bash
# The demo's thermal section (issue 11, docs/calibration.md "Thermal
# calibration"): a board with an ICM-42688-class thermal drift, a 20-minute
# sweep (six poses cycled, -20 to +70 C), sins-calib --method thermal on the
# calibration without a model, then a warm-up at rest from -10 C to +50 C
# replayed without and with the fitted model: the parity residuals' mean
# against temperature before and after (residual_vs_temp.png) and the fit
# (thermal_fit.png, from sins-calib --plot).
#   demo_thermal.sh BIN_DIR OUT_DIR
set -euo pipefail
bin=$1
out=$2
d=$out/thermal
mkdir -p "$d"
board='"accel": {"all": {"noise_counts": 4.5},
  "x": {"bias": 20, "misalign_deg": [0.3, 0, 0.2], "bias_tc": [0.6, 0.004, -2e-5], "scale_tc": [5e-5, 2e-7]},
  "y": {"bias": -30, "misalign_deg": [0, 0.2, 0.1], "bias_tc": [-0.5, 0.003], "scale_tc": [-4e-5]},
  "z": {"bias": 10, "bias_tc": [0.7, -0.002], "scale_tc": [6e-5, 1e-7]},
  "0": {"bias": 5, "misalign_deg": [0.2, 0.2, 0], "bias_tc": [-0.65, 0.001], "scale_tc": [3e-5]}},
 "gyro": {"all": {"noise_counts": 0.75},
  "x": {"misalign_deg": [0, 0.3, 0.1], "bias_tc": [0.08]}, "y": {"misalign_deg": [0.2, 0, 0.2], "bias_tc": [-0.07, 0.0004]},
  "z": {"bias_tc": [0.09, -0.0002]}, "0": {"bias_tc": [-0.085]}}'
segs=""
faces=(+z -z +x -x +y -y)
for k in $(seq 0 70); do
    segs="$segs${segs:+, }{\"type\": \"static\", \"duration_s\": 15, \"move_s\": 2, \"face_up\": \"${faces[$((k % 6))]}\"}"
done
cat > "$d/sweep.json" <<EOF2
{"format": "sins-scenario/1", "name": "thermal sweep", "rate_hz": 1000, "seed": 5,
 "temperature": {"profile": "ramp", "start_c": -20, "end_c": 70, "ramp_s": 1200, "lag_s": [0, 3, 6, 9]},
 $board, "segments": [$segs]}
EOF2
cat > "$d/warm.json" <<EOF2
{"format": "sins-scenario/1", "name": "warm-up", "rate_hz": 1000, "seed": 9,
 "temperature": {"profile": "warmup", "start_c": -10, "end_c": 50, "tau_s": 100, "lag_s": [0, 5, 10, 20]},
 $board, "segments": [{"type": "static", "duration_s": 400, "face_up": "+z"}]}
EOF2
echo "demo: thermal sweep -20 -> +70 C (20 min, six poses), thermal calibration, warm-up -10 -> +50 C" >&2
"$bin/sins-sim" "$d/sweep.json" -o "$d/sweep.csv" --cal-out "$d/truth.json"
"$bin/sins-sim" "$d/warm.json" -o "$d/warm.csv"
/usr/bin/python3 -I -c '
import json, sys
c = json.load(open(sys.argv[1]))
for t in ("accel", "gyro"):
    c[t].pop("thermal", None)
json.dump(c, open(sys.argv[2], "w"), indent=1)' "$d/truth.json" "$d/base.json"
echo
echo "== Thermal calibration and compensation (docs/calibration.md, docs/fixed-point.md) =="
"$bin/sins-calib" "$d/sweep.csv" --method thermal --base "$d/base.json" -o "$d/thermal.cal.json" --plot "$d"
"$bin/sins-replay" --cal "$d/base.json" "$d/warm.csv" -o "$d/before.csv"
"$bin/sins-replay" --cal "$d/thermal.cal.json" "$d/warm.csv" -o "$d/after.csv"
/usr/bin/python3 -I "$(dirname "$0")/demo_thermal.py" "$d" "$out"

#!/usr/bin/env bash
# make demo: simulate a board with realistic errors (sins-sim), take it
# through the six calibration poses, calibrate, fly a profile with rotation
# in which one sensor fails, replay both through the unchanged firmware
# (sins-replay), and write build/demo/report.txt and PNG plots. Section 5:
# the board calibrates itself over CAN (gyros from the turns between its
# faces) and flies with that calibration, both parity checks quiet.
# The scenarios are embedded below (one board, two motions).
#   DEMO_OUT=dir  output directory (default build/demo)
#   SINS_BIN=dir  the tools (default build/demo-build/bin, the demo preset:
#                 make demo builds it; the tests give build/host/bin)
#   DEMO_SEED=n   noise seed (default 2026)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${SINS_BIN:-$root/build/demo-build/bin}
out=${DEMO_OUT:-$root/build/demo}
seed=${DEMO_SEED:-2026}
mkdir -p "$out"

# The board: every sensor with its own axis error, scale error and bias;
# noise densities of a consumer MEMS IMU; accelerometers 2 cm off the centre.
board='"rate_hz": 500,
  "accel_lsb_per_g": 4096, "gyro_lsb_per_dps": 16.4,
  "board_radius_m": 0.02,
  "accel": {"all": {"noise_density": 120, "bias_rw": 0.02},
            "x": {"misalign_deg": [0, 0.8, -0.5], "scale_err": 0.018, "bias": 62},
            "y": {"misalign_deg": [0.6, 0, 0.9], "scale_err": -0.012, "bias": -85},
            "z": {"misalign_deg": [-0.7, 0.4, 0], "scale_err": 0.009, "bias": 40},
            "0": {"misalign_deg": [1.1, -0.6, 0.3], "scale_err": -0.021, "bias": -55}},
  "gyro": {"all": {"noise_density": 5},
           "x": {"misalign_deg": [0, 0.5, 0.3], "scale_err": 0.011, "bias": 14},
           "y": {"misalign_deg": [0.4, 0, -0.6], "scale_err": -0.007, "bias": -22},
           "z": {"misalign_deg": [0.2, -0.5, 0], "scale_err": 0.006, "bias": 9},
           "0": {"misalign_deg": [-0.5, 0.3, 0.6], "scale_err": 0.014, "bias": -12}}'
fault_t=12
cat > "$out/poses.scenario.json" <<JSON
{
  "format": "sins-scenario/1",
  "name": "demo: six calibration poses",
  "seed": $seed,
  $board,
  "initial": {"face_up": "+z"},
  "segments": [
    {"type": "static", "face_up": "+x", "move_s": 2, "duration_s": 4},
    {"type": "static", "face_up": "-x", "move_s": 2, "duration_s": 4},
    {"type": "static", "face_up": "+y", "move_s": 2, "duration_s": 4},
    {"type": "static", "face_up": "-y", "move_s": 2, "duration_s": 4},
    {"type": "static", "face_up": "+z", "move_s": 2, "duration_s": 4},
    {"type": "static", "face_up": "-z", "move_s": 2, "duration_s": 4}
  ]
}
JSON
cat > "$out/flight.scenario.json" <<JSON
{
  "format": "sins-scenario/1",
  "name": "demo: flight with a failing accelerometer, then a tilted rest",
  "seed": $((seed + 1)),
  $board,
  "segments": [
    {"type": "static", "face_up": "+z", "duration_s": 2},
    {"type": "flight", "duration_s": 20},
    {"type": "static", "rpy_deg": [35, 30, 0], "move_s": 2, "duration_s": 8}
  ],
  "faults": [{"sensor": "accel.y", "kind": "bias_step", "t_s": $fault_t, "value": 150}]
}
JSON
# Turned by hand: 24 orientations (no level surface needed) with the turns
# between them, for the least-squares method: both triads, A_0 and G_0, the
# accelerometer positions.
/usr/bin/python3 -I - "$out/hand.scenario.json" "$seed" "$board" <<'PY'
import json, random, sys
path, seed, board = sys.argv[1], int(sys.argv[2]), sys.argv[3]
rng = random.Random(seed)
segs = [{"type": "static", "face_up": "+z", "duration_s": 3}]
for _ in range(24):
    segs.append({"type": "static", "move_s": 1.5, "duration_s": 3,
                 "rpy_deg": [round(rng.uniform(-180, 180), 1), round(rng.uniform(-85, 85), 1),
                             round(rng.uniform(-180, 180), 1)]})
sc = json.loads('{"format": "sins-scenario/1", "name": "demo: 24 poses turned by hand", '
                '"seed": %d, %s}' % (seed + 2, board))
sc["segments"] = segs
json.dump(sc, open(path, "w"), indent=1)
PY

echo "demo: simulating the six calibration poses (36 s at 500 Hz)" >&2
"$bin/sins-sim" "$out/poses.scenario.json" -o "$out/poses.csv" --truth "$out/poses.truth.csv" \
    --cal-out "$out/true.cal.json"
echo "demo: simulating the flight, accel.y bias step of 150 counts at ${fault_t} s (32 s)" >&2
"$bin/sins-sim" "$out/flight.scenario.json" -o "$out/flight.csv" --truth "$out/flight.truth.csv"

echo "demo: simulating 24 poses turned by hand (110 s at 500 Hz)" >&2
"$bin/sins-sim" "$out/hand.scenario.json" -o "$out/hand.csv"

echo "demo: calibrating the six poses with sins-calib --method six-position (the board's method)" >&2
"$bin/sins-calib" "$out/poses.csv" --method six-position -o "$out/found.cal.json" > "$out/calib.txt"
echo "demo: calibrating the hand-turned poses with sins-calib --method lsq" >&2
"$bin/sins-calib" "$out/hand.csv" --method lsq -o "$out/lsq.cal.json" > "$out/calib_lsq.txt"
cal_source="sins-calib --method six-position (report in calib.txt)"

echo "demo: replaying the poses without and with the calibration" >&2
"$bin/sins-replay" "$out/poses.csv" -o "$out/poses.uncal.out.csv"
"$bin/sins-replay" --cal "$out/found.cal.json" "$out/poses.csv" -o "$out/poses.cal.out.csv"
echo "demo: replaying the flight with the lsq calibration (it has the gyro triad and G_0)" >&2
"$bin/sins-replay" --cal "$out/lsq.cal.json" "$out/flight.csv" -o "$out/flight.out.csv"

echo "demo: report and plots" >&2
/usr/bin/python3 -I "$root/scripts/demo_report.py" "$out" "$fault_t" "accel.y" "bias_step of 150 counts" \
    "$cal_source" > "$out/report.txt"
cat "$out/report.txt"
# issue 14: the increments on a coning motion against the exact solution
"$root/scripts/demo_coning.sh" "$bin" "$out" | tee -a "$out/report.txt"
# 4. Noise characterisation: 30 minutes at rest, Allan deviation, table and plots
/usr/bin/python3 -I "$root/scripts/demo_noise.py" "$bin" "$out" "$seed" "$board" "$out/lsq.cal.json" |
    tee -a "$out/report.txt"

# issue 12 item 4: the board's own calibration procedure over CAN (its gyros
# from the turns), then the flight with it; exit 1 when the turns are not quiet
/usr/bin/python3 -I "$root/scripts/demo_boardcal.py" "$bin" "$out" "$seed" "$root" | tee -a "$out/report.txt"

# issue 11: thermal calibration and compensation on a warming board
"$root/scripts/demo_thermal.sh" "$bin" "$out" | tee -a "$out/report.txt"
echo "demo: wrote $out/report.txt, $out/poses.png, $out/residual.png, $out/allan_accel.png, $out/allan_gyro.png, $out/residual_vs_temp.png, $out/thermal_fit.png" >&2

#!/usr/bin/env bash
# make demo: replay the committed six-pose recording with and without its
# calibration through the unchanged firmware, and report |a| - g per pose
# and the parity residual statistics. Output in build/demo/.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=$root/build/host/bin
out=$root/build/demo
mkdir -p "$out"
rec=$root/tests/data/demo_poses.csv
cal=$root/tests/data/demo_poses.cal.json

echo "demo: replaying $(basename "$rec") without calibration" >&2
"$bin/sins-replay" "$rec" -o "$out/uncalibrated.csv"
echo "demo: replaying it with $(basename "$cal")" >&2
"$bin/sins-replay" --cal "$cal" "$rec" -o "$out/calibrated.csv"

report() { # csv label
    awk -F, -v label="$2" '
    NR == 1 { next }
    {
        a = sqrt($2^2 + $3^2 + $4^2); d = a - 9.80665
        # the pose: the axis nearest to vertical and its sign
        p = 1; m = $2; if ($3^2 > m^2) { p = 2; m = $3 } if ($4^2 > m^2) { p = 3; m = $4 }
        k = (m > 0 ? "+" : "-") substr("xyz", p, 1)
        n[k]++; s[k] += d; ss[k] += d * d
        ra += $8; ra2 += $8 * $8; if ($8^2 > ramax^2) ramax = $8
        rg += $9; rg2 += $9 * $9; if ($9^2 > rgmax^2) rgmax = $9
        rows++; if (flags == "") flags = $10; else if (flags != $10) flags = "mixed"
    }
    END {
        printf "%s (%d rows, flags %s)\n", label, rows, flags
        printf "  pose   |a|-g mean [m/s^2]   rms [m/s^2]\n"
        split("+x -x +y -y +z -z", order, " ")
        for (i = 1; i <= 6; i++) { k = order[i]; if (n[k] == 0) continue
            printf "  %-4s   %+18.6f   %11.6f\n", k, s[k] / n[k], sqrt(ss[k] / n[k]) }
        printf "  accel residual ra: mean %+.6f  std %.6f  max|.| %.6f m/s^2\n", ra / rows,
            sqrt(ra2 / rows - (ra / rows)^2), (ramax < 0 ? -ramax : ramax)
        printf "  gyro  residual rg: mean %+.6f  std %.6f  max|.| %.6f rad/s\n", rg / rows,
            sqrt(rg2 / rows - (rg / rows)^2), (rgmax < 0 ? -rgmax : rgmax)
    }' "$1"
}

{
    echo "sins-imu demo: six static poses (+-x, +-y, +-z up), 2 s each at 200 Hz"
    echo "recording: tests/data/demo_poses.csv; calibration: tests/data/demo_poses.cal.json"
    echo
    report "$out/uncalibrated.csv" "without calibration (nominal scale, ideal axes; flag 15)"
    echo
    report "$out/calibrated.csv" "with the calibration in force"
    echo
    echo "first corrected rows (t_us,ax,ay,az,gx,gy,gz,ra,rg,flags):"
    sed -n 2,4p "$out/calibrated.csv"
    echo
    echo "not there yet: the simulator, on-board calibration and fault isolation (issues 3, 4, 7)."
} | tee "$out/report.txt"
echo "demo: report in build/demo/report.txt" >&2

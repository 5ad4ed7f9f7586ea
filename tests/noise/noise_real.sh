#!/usr/bin/env bash
# The noise figures of the shared real recordings (docs/calibration.md,
# "Noise characterisation": the measured table): each imported as
# docs/import.md says, then sins-calib --method noise on its longest still
# stretch (the one the refusal of the whole recording names) or, where the
# rows are not evenly spaced, on the evenly spaced part before the first gap.
#   tests/noise/noise_real.sh [OUT_DIR]   (default build/noise_real; needs make host)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bin=$root/build/host/bin
R=${SINS_REAL_DATA:-$root/../shared/data/real}
[ -d "$R" ] || R=/work/shared/data/real
out=${1:-$root/build/noise_real}
mkdir -p "$out"
cd "$out"
"$bin/sins-import" "$R/xsens_acc.mat" --gyro "$R/xsens_gyro.mat" --lsb 4050 -o xsens.csv 2>/dev/null
"$bin/sins-import" "$R/t265_acc.mat" --units mps2 --lsb 8192 --gyro "$R/t265_gyr.mat" --gyro-units rads \
    --gyro-lsb 65.5 --retime -o t265.csv 2>/dev/null
"$bin/sins-import" --format mpu-csv --lsb 16384 "$R/mpu9250_six_position/six_position_test_data.csv" \
    -o mpu9250.csv 2>/dev/null
cut_lines() { # IN OUT FIRST LAST: the preamble, the header and lines FIRST..LAST
    awk -v a="$3" -v b="$4" '/^#/ || /^t_us/ || (NR >= a && NR <= b)' "$1" > "$2"
}
for f in xsens t265 mpu9250; do
    cp $f.csv $f.still.csv
    a=1
    b=$(wc -l < $f.csv)
    # at most 12 tries: to the longest still stretch, or to the longer side of
    # a row where the spacing breaks
    for _ in $(seq 12); do
        if "$bin/sins-calib" $f.still.csv --method noise -o $f.noise.json --plot "$f.plots" > $f.txt 2> $f.err; then
            : > $f.err
            break
        fi
        echo "$f (lines $a-$b): $(cat $f.err)"
        if us=$(grep -o 'the rows are [0-9.]* us apart on average' $f.err | awk '{ print $4 }'); then
            # this stretch's own rate (what sins-import estimates for it)
            sed -i "s/^# rate_hz=.*/# rate_hz=$(awk -v u="$us" 'BEGIN { printf "%d", 1e6 / u + 0.5 }')/" $f.still.csv
            continue
        elif lines=$(grep -o 'longest still stretch is .*(lines [0-9]*-[0-9]*)' $f.err); then
            a=$(echo "$lines" | sed 's/.*lines \([0-9]*\)-.*/\1/')
            b=$(echo "$lines" | sed 's/.*-\([0-9]*\))$/\1/')
        elif l=$(grep -o "$f.still.csv:[0-9]*" $f.err | cut -d: -f2) && [ -n "$l" ]; then
            # line l of the cut file, back to the full file's line by its t_us
            k=$(awk -v l="$l" 'NR == l { print $1 }' FS=, $f.still.csv)
            L=$(grep -n "^$k," $f.csv | head -1 | cut -d: -f1)
            if [ $((L - a)) -ge $((b - L)) ]; then b=$((L - 1)); else a=$L; fi
        else
            break
        fi
        cut_lines $f.csv $f.still.csv "$a" "$b"
    done
    if [ -s $f.err ] && ! grep -q '^wrote ' $f.txt; then
        echo "== $f: no still, evenly spaced stretch long enough: $(cat $f.err)"
        continue
    fi
    echo "== $f: lines $a-$b of the import, $(grep -vc -e '^#' -e '^t_us' $f.still.csv) rows"
    cat $f.txt
done

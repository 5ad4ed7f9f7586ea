#!/usr/bin/env bash
# sins-import: each shared data set imports with the command of docs/import.md
# and reads back through the project's reader (rec_probe, rec.h) with the
# right row count, rate and first/last values (computed here from the source
# with awk, independently of the importer); non-increasing times rejected at
# their line or re-timed with --retime; bad inputs give exit 2, FILE:LINE (or
# FILE: for the whole file, with no program name before it) and no output.
#   test_import.sh BIN_DIR REAL_DATA_DIR
set -uo pipefail
bin=$1
D=$2
imp=$bin/sins-import
probe=$bin/../tests/rec_probe # the test helpers beside the tools' bin/
[ -d "$D" ] || { echo "FAIL: no shared data at $D (set SINS_REAL_DATA)"; exit 1; }
. "$(dirname "$0")/../lib/check.sh"

# expected probe line for source row N of a t x y z file: t_us, counts
# after offset / conversion (awk: independent of the importer's C code)
exp_row() { # file line sep scale offset [gyro-file gscale goffset]
    awk -v L="$2" -v s="$4" -v o="$5" -F"$3" 'NR==L {
        n = 0; for (i = 1; i <= NF; i++) if ($i != "") f[++n] = $i
        t = f[1] * 1e6; printf "%.0f", int(t + 0.5)
        for (k = 2; k <= 4; k++) { v = f[k] * s; r = (v < 0) ? -int(-v + 0.5) : int(v + 0.5); printf ",%d", r - o }
        exit }' "$1"
}

check_probe() { # name rec expected-rate expected-rows expected-first expected-last
    local out
    if ! out=$("$probe" "$2" 2> "$tmp/perr"); then
        ko "$1: rec_probe refused: $(cat "$tmp/perr")"
        return
    fi
    local l1 first last
    l1=$(sed -n 1p <<< "$out"); first=$(sed -n 2p <<< "$out"); last=$(sed -n 3p <<< "$out")
    if [[ "$l1" == "rate_hz=$3 rows=$4 "* ]] && [ "$first" = "first=$5" ] && [ "$last" = "last=$6" ]; then
        ok "$1: $4 rows at $3 Hz, first and last rows exact"
    else
        ko "$1: got '$l1' '$first' '$last', want rate $3 rows $4 first=$5 last=$6"
    fi
}

# 1. xsens accel + gyro, raw counts, zero at 32768 (auto offset)
A=$D/xsens_acc.mat G=$D/xsens_gyro.mat
if "$imp" "$A" --gyro "$G" --lsb 4050 -o "$tmp/xsens.csv" 2> "$tmp/err"; then
    n=$(wc -l < "$A")
    fa=$(exp_row "$A" 1 ' ' 1 32768); fg=$(exp_row "$G" 1 ' ' 1 32768 | cut -d, -f2-)
    la=$(exp_row "$A" "$n" ' ' 1 32768); lg=$(exp_row "$G" "$n" ' ' 1 32768 | cut -d, -f2-)
    check_probe "xsens acc+gyro" "$tmp/xsens.csv" 100 "$n" "$fa,0,$fg,0" "$la,0,$lg,0"
    grep -qx '# accel_count_offset=32768,32768,32768' "$tmp/xsens.csv" &&
        grep -qx '# accel_lsb_per_g=4050' "$tmp/xsens.csv" &&
        grep -qx '# gyro_count_offset=32768,32768,32768' "$tmp/xsens.csv" &&
        ok "xsens: offset and LSB stated in the metadata" || ko "xsens metadata"
    "$bin/sins-replay" "$tmp/xsens.csv" -o "$tmp/xsens.out" &&
        [ "$(wc -l < "$tmp/xsens.out")" -eq $((n + 1)) ] &&
        ok "xsens import replays through sins-replay" || ko "xsens replay"
else
    ko "xsens import: $(cat "$tmp/err")"
fi
# 1b. explicit offset 0 keeps the raw counts
"$imp" "$A" --offset 0 -o "$tmp/xraw.csv" 2> "$tmp/err" &&
    check_probe "xsens raw counts, --offset 0" "$tmp/xraw.csv" 100 "$(wc -l < "$A")" \
        "$(exp_row "$A" 1 ' ' 1 0),0,0,0,0,0" "$(exp_row "$A" "$(wc -l < "$A")" ' ' 1 0),0,0,0,0,0" ||
    ko "xsens --offset 0: $(cat "$tmp/err")"
# 1c. --kind gyro alone: gyro columns, accel zero-filled with a warning
"$imp" "$G" --kind gyro -o "$tmp/xg.csv" 2> "$tmp/err" && grep -q 'warning: no accelerometer' "$tmp/err" &&
    check_probe "xsens gyro only (--kind gyro)" "$tmp/xg.csv" 100 "$(wc -l < "$G")" \
        "$(exp_row "$G" 1 ' ' 1 32768 | cut -d, -f1),0,0,0,0,$(exp_row "$G" 1 ' ' 1 32768 | cut -d, -f2-),0" \
        "$(exp_row "$G" "$(wc -l < "$G")" ' ' 1 32768 | cut -d, -f1),0,0,0,0,$(exp_row "$G" "$(wc -l < "$G")" ' ' 1 32768 | cut -d, -f2-),0" ||
    ko "xsens --kind gyro: $(cat "$tmp/err")"

# 2. T265: m/s^2 and rad/s, repeated 2-decimal times
A=$D/t265_acc.mat G=$D/t265_gyr.mat
"$imp" "$A" --units mps2 --lsb 8192 --gyro "$G" --gyro-units rads --gyro-lsb 65.5 -o "$tmp/t265.csv" 2> "$tmp/err"
rc=$?
want=$(awk 'NR>1 && $1+0 <= p { print NR; exit } { p = $1 + 0 }' "$A")
[ $rc -eq 2 ] && grep -q "^$A:$want: timestamp .* is not after the previous" "$tmp/err" &&
    [ ! -e "$tmp/t265.csv" ] && ok "t265 without --retime: refused at line $want, no output" ||
    ko "t265 reject rc=$rc: $(head -2 "$tmp/err")"
if "$imp" "$A" --units mps2 --lsb 8192 --gyro "$G" --gyro-units rads --gyro-lsb 65.5 --retime \
    -o "$tmp/t265.csv" 2> "$tmp/err"; then
    n=$(wc -l < "$A")
    nwarn=$(grep -c ': warning: timestamp' "$tmp/err")
    nrep=$(awk 'NR>1 && $1+0 <= p { c++ } { p = $1 + 0 } END { print c + 0 }' "$A")
    grep -q "^$A:$want: warning: timestamp" "$tmp/err" && [ "$nwarn" -ge "$nrep" ] &&
        grep -qx "# import_retimed_rows=$nwarn" "$tmp/t265.csv" &&
        ok "t265 --retime: $nwarn rows re-timed, each reported with its line" ||
        ko "t265 retime warnings: $nwarn vs $nrep"
    # accel m/s^2 -> counts: v / 9.80665 * 8192; gyro rad/s -> v * 180/pi * 65.5
    sa=$(echo "8192 / 9.80665" | bc -l); sg=$(echo "65.5 * 45 / a(1)" | bc -l)
    fa=$(exp_row "$A" 1 ' ' "$sa" 0); fg=$(exp_row "$G" 1 ' ' "$sg" 0 | cut -d, -f2-)
    # the last row keeps its time only if the source's last time is new; take it from the output
    lt=$(tail -1 "$tmp/t265.csv" | cut -d, -f1)
    la=$(exp_row "$A" "$n" ' ' "$sa" 0 | cut -d, -f2-); lg=$(exp_row "$G" "$n" ' ' "$sg" 0 | cut -d, -f2-)
    check_probe "t265 acc+gyro --retime" "$tmp/t265.csv" 200 "$n" "$fa,0,$fg,0" "$lt,$la,0,$lg,0"
    # end to end: sins-replay's nominal-scale output equals the source's physical
    # values within half an LSB (accel 9.80665/8192/2, gyro pi/180/65.5/2) plus
    # the fixed-point rounding
    if "$bin/sins-replay" "$tmp/t265.csv" -o "$tmp/t265.out"; then
        paste -d' ' "$A" "$G" <(tail -n +2 "$tmp/t265.out" | tr , ' ') | awk '
            function d(a, b) { return a > b ? a - b : b - a }
            { for (k = 2; k <= 4; k++) { e = d($k, $(k + 8)); if (e > ma) ma = e
                                          e = d($(k + 4), $(k + 11)); if (e > mg) mg = e } }
            END { printf "max |error| accel %.6f m/s^2, gyro %.7f rad/s\n", ma, mg
                  exit !(ma <= 0.0006 && mg <= 0.000134) }' > "$tmp/cmp" &&
            ok "t265 replayed at the nominal scale matches the source: $(cat "$tmp/cmp")" ||
            ko "t265 replay vs source: $(cat "$tmp/cmp")"
    else
        ko "t265 replay"
    fi
else
    ko "t265 retime import: $(tail -2 "$tmp/err")"
fi

# 3. MPU-9250 CSV in g, two header lines
M=$D/mpu9250_six_position/six_position_test_data.csv
if "$imp" --format mpu-csv --lsb 16384 "$M" -o "$tmp/mpu.csv" 2> "$tmp/err"; then
    n=$(wc -l < "$M")
    check_probe "mpu9250 csv" "$tmp/mpu.csv" 179 $((n - 2)) "$(exp_row "$M" 3 , 16384 0),0,0,0,0,0" \
        "$(exp_row "$M" "$n" , 16384 0),0,0,0,0,0"
    "$bin/sins-replay" "$tmp/mpu.csv" -o "$tmp/mpu.out" &&
        paste -d, <(tail -n +3 "$M") <(tail -n +2 "$tmp/mpu.out") | awk -F, '
            function d(a, b) { return a > b ? a - b : b - a }
            { for (k = 2; k <= 4; k++) { e = d($k * 9.80665, $(k + 4)); if (e > m) m = e } }
            END { printf "max |error| %.6f m/s^2\n", m; exit !(NR > 10000 && m <= 0.0003) }' > "$tmp/cmp" &&
        ok "mpu9250 replayed at the nominal scale matches the source in g: $(cat "$tmp/cmp")" ||
        ko "mpu9250 replay vs source: $(cat "$tmp/cmp")"
    "$imp" --format mpu-csv --lsb 16384 --rate 180 "$M" -o "$tmp/mpu180.csv" &&
        grep -qx '# rate_hz=180' "$tmp/mpu180.csv" && grep -qx '# import_rate=given' "$tmp/mpu180.csv" &&
        ok "--rate overrides the estimate" || ko "--rate"
else
    ko "mpu import: $(cat "$tmp/err")"
fi

# 4. small inputs: re-timing arithmetic, bad inputs at their line
printf '0.00 1 2 3\n0.01 4 5 6\n0.01 7 8 9\n0.005 1 1 1\n0.04 2 2 2\n' > "$tmp/rep.mat"
"$imp" "$tmp/rep.mat" --rate 100 --offset 0 -o "$tmp/rep.csv" 2> "$tmp/err"
rc=$?
[ $rc -eq 2 ] && grep -q "$tmp/rep.mat:3: timestamp 10000 us is not after the previous row's 10000 us" "$tmp/err" &&
    [ ! -e "$tmp/rep.csv" ] && ok "repeated timestamp refused at line 3" || ko "repeat rc=$rc $(cat "$tmp/err")"
"$imp" "$tmp/rep.mat" --rate 100 --offset 0 --retime -o "$tmp/rep.csv" 2> "$tmp/err" &&
    [ "$(grep -v '^#' "$tmp/rep.csv" | tr '\n' ' ')" = "t_us,ax,ay,az 0,1,2,3 10000,4,5,6 20000,7,8,9 30000,1,1,1 40000,2,2,2 " ] &&
    grep -q "rep.mat:3: warning" "$tmp/err" && grep -q "rep.mat:4: warning" "$tmp/err" &&
    ok "--retime puts repeated and out-of-order rows on previous + 1/rate" ||
    ko "retime small: $(cat "$tmp/rep.csv" "$tmp/err")"
# CRLF, BOM, trailing blank lines, tabs
printf '\xef\xbb\xbf0.5\t1  2 3\r\n0.6 4 5 6\r\n\r\n\n' > "$tmp/crlf.mat"
"$imp" "$tmp/crlf.mat" -o "$tmp/crlf.csv" 2> "$tmp/err" &&
    [ "$(grep -v '^#' "$tmp/crlf.csv" | tr '\n' ' ')" = "t_us,ax,ay,az 500000,1,2,3 600000,4,5,6 " ] &&
    grep -qx '# rate_hz=10' "$tmp/crlf.csv" && ok "BOM, CRLF, tabs and trailing blank lines accepted" ||
    ko "crlf: $(cat "$tmp/err")"

# a float value beyond the 16-bit full scale: a warning with its line, the count kept
printf '0 0 0 1\n0.01 0 2.5 1\n0.02 0 -3 1\n' > "$tmp/fs.mat"
"$imp" "$tmp/fs.mat" --units g --lsb 16384 -o "$tmp/fs.csv" 2> "$tmp/err" &&
    grep -q "fs.mat:2: warning: 2 values at or beyond +-32767 counts" "$tmp/err" &&
    [ "$(tail -2 "$tmp/fs.csv" | tr '\n' ' ')" = "10000,0,40960,16384 20000,0,-49152,16384 " ] &&
    ok "values beyond full scale: warning at the first line, counts kept" || ko "full scale: $(cat "$tmp/err")"

bad() { # name content expected-line|- expected-reason [options] ("-": FILE: reason, the whole file)
    printf "$2" > "$tmp/bad.in"
    echo keep > "$tmp/out.csv"
    # shellcheck disable=SC2086
    "$imp" "$tmp/bad.in" ${5:-} -o "$tmp/out.csv" 2> "$tmp/err"
    local rc=$? where="$tmp/bad.in:$3: "
    [ "$3" = - ] && where="$tmp/bad.in: "
    if [ $rc -eq 2 ] && grep -q "^$where$4" "$tmp/err" &&
        [ "$(cat "$tmp/out.csv")" = keep ] && [ -z "$(ls "$tmp" | grep '\.tmp\.')" ]; then
        ok "bad input ($1): exit 2 at line $3"
    else
        ko "bad input ($1): rc=$rc $(cat "$tmp/err")"
    fi
}
bad "empty file" '' - "empty file"
bad "blank lines only" '\n\n' 3 "no data rows"
bad "non-numeric value" '0 1 2 3\n0.1 1 x 3\n' 2 "y value 'x' is not a decimal number"
bad "non-numeric time" '0 1 2 3\nabc 1 2 3\n' 2 "time 'abc' is not"
bad "3 columns" '0 1 2 3\n0.1 1 2\n' 2 "expected 4 columns 't x y z' (or 5: 't x y z temp_c'), found 3"
bad "6 columns" '0 1 2 3\n0.1 1 2 3 4 5\n' 2 "expected 4 columns 't x y z' (or 5: 't x y z temp_c'), found 6"
bad "5 columns after 4" '0 1 2 3\n0.1 1 2 3 4\n' 2 "5 columns, but the first data row (line 1) has 4"
bad "4 columns after 5" '0 1 2 3 20\n0.1 1 2 3\n' 2 "4 columns, but the first data row (line 1) has 5"
bad "temperature not a number" '0 1 2 3 20\n0.1 1 2 3 warm\n' 2 "temperature 'warm' is not a decimal number"
bad "temperature out of range" '0 1 2 3 20\n0.1 1 2 3 130\n' 2 "temperature 130 C is outside \\[-60, 125\\] C"
bad "mpu csv temperature nan" 'h1\nh2\n0,1,2,3,20\n0.1,1,2,3,nan\n' 4 "temperature 'nan' is not" "--format mpu-csv"
bad "nan" '0 1 2 3\n0.1 nan 2 3\n' 2 "x value 'nan' is not"
bad "inf" '0 1 2 3\n0.1 1 inf 3\n' 2 "y value 'inf' is not"
bad "hex float" '0 1 2 3\n0.1 0x10 2 3\n' 2 "x value '0x10' is not"
bad "overflowing double" '0 1 2 3\n0.1 1 2 1e999\n' 2 "z value '1e999' is not"
bad "fractional count" '0 1 2 3\n0.1 1.5 2 3\n' 2 "x value 1.5 is not an integer count"
bad "count beyond int32" '0 1 2 3\n0.1 1 2 3e12\n' 2 "z value .* outside signed 32-bit"
bad "negative time" '0 1 2 3\n-0.1 1 2 3\n' 2 "time .* is outside"
bad "blank line inside" '0 1 2 3\n\n0.2 1 2 3\n' 2 "blank line between data rows"
bad "NUL byte" '0 1 2 3\n0.1 1\0 2 3\n' 2 "NUL byte"
bad "one row, no rate" '0 1 2 3\n' 1 "cannot estimate the sample rate"
bad "g value out of range" '0 1 2 3\n0.1 1 2 3e6\n' 2 "z value .* outside signed 32-bit" "--units g --lsb 16384"
bad "mpu csv 3 columns" 'h1\nh2\n0,1,2,3\n0.1,1,2\n' 4 "expected 4 columns" "--format mpu-csv"
bad "mpu csv header only" 'h1\nh2\n' 3 "no data rows" "--format mpu-csv"
head -c 70000 /dev/zero | tr '\0' 1 > "$tmp/long.txt"; printf '0 1 2 3\n' > "$tmp/l.in"; cat "$tmp/long.txt" >> "$tmp/l.in"
"$imp" "$tmp/l.in" -o "$tmp/l.csv" 2> "$tmp/err"
[ $? -eq 2 ] && grep -q "l.in:2: line is longer than" "$tmp/err" && ok "over-long line refused" || ko "long line $(cat "$tmp/err")"
# merge: different times / row counts
printf '0 1 2 3\n0.01 1 2 3\n0.02 1 2 3\n' > "$tmp/a.mat"
printf '0 1 2 3\n0.01 1 2 3\n0.03 1 2 3\n' > "$tmp/g.mat"
"$imp" "$tmp/a.mat" --gyro "$tmp/g.mat" -o "$tmp/m.csv" 2> "$tmp/err"
[ $? -eq 2 ] && grep -q "g.mat:3: timestamp 30000 us differs from $tmp/a.mat:3's 20000 us" "$tmp/err" &&
    ok "merge refuses different timestamps at their line" || ko "merge times: $(cat "$tmp/err")"
printf '0 1 2 3\n0.01 1 2 3\n' > "$tmp/g.mat"
"$imp" "$tmp/a.mat" --gyro "$tmp/g.mat" -o "$tmp/m.csv" 2> "$tmp/err"
[ $? -eq 2 ] && grep -q "a.mat:3: row 3 has no counterpart" "$tmp/err" &&
    ok "merge refuses different row counts" || ko "merge count: $(cat "$tmp/err")"

# 4b. temperatures: a fifth column (C) becomes temp_x, temp_y, temp_z
# (centi-degrees, rounded; one chip: no temp_0). None of the shared data
# sets has one (README: t x y z only), so the xsens accel file gets a warming
# temperature added here (awk, 2 decimals like a chip's register, 20 C +
# 0.05 C/s), in either file of a merge, and in the MPU CSV format.
A=$D/xsens_acc.mat G=$D/xsens_gyro.mat
awk '{ printf "%s %s %s %s %.2f\n", $1, $2, $3, $4, 20 + 0.05 * $1 }' "$A" > "$tmp/xsens_t.mat"
awk '{ printf "%s %s %s %s %.2f\n", $1, $2, $3, $4, -5.555 - 0.01 * $1 }' "$G" > "$tmp/xsens_gt.mat"
ctemp() { # file line col: round(col * 100) half away from zero
    awk -v L="$2" -v c="$3" 'NR==L { v = $c * 100; printf "%d", (v < 0) ? -int(-v + 0.5) : int(v + 0.5); exit }' "$1"
}
n=$(wc -l < "$A")
for case in "accel" "gyro"; do
    if [ $case = accel ]; then
        args=("$tmp/xsens_t.mat" --gyro "$G"); tf=$tmp/xsens_t.mat
    else
        args=("$A" --gyro "$tmp/xsens_gt.mat"); tf=$tmp/xsens_gt.mat
    fi
    if "$imp" "${args[@]}" --lsb 4050 -o "$tmp/xsens_t.csv" 2> "$tmp/err"; then
        t1=$(ctemp "$tf" 1 5); tn=$(ctemp "$tf" "$n" 5)
        out=$("$probe" "$tmp/xsens_t.csv" | sed -n 4p)
        [ "$out" = "temps=temp_x,temp_y,temp_z first_temp=$t1,$t1,$t1,0 last_temp=$tn,$tn,$tn,0" ] &&
            ok "temperature in the $case file: temp_x..temp_z, first and last exact ($t1, $tn)" ||
            ko "temperature ($case): '$out', want $t1 .. $tn"
        grep -q '^t_us,ax,ay,az,gx,gy,gz,temp_x,temp_y,temp_z$' "$tmp/xsens_t.csv" &&
            grep -qx "# import_temp_source=$(basename "$tf")" "$tmp/xsens_t.csv" &&
            ok "temperature ($case): header and source in the metadata" || ko "temperature ($case) header"
        # the counts are those of the import without the column
        diff <(grep -v '^#' "$tmp/xsens.csv") <(grep -v '^#' "$tmp/xsens_t.csv" | cut -d, -f1-7) > /dev/null &&
            ok "temperature ($case): the same counts as without it" || ko "temperature ($case): counts differ"
    else
        ko "temperature import ($case): $(cat "$tmp/err")"
    fi
done
# issue 11's target: temperature columns and a calibration without a thermal
# model: the same bytes out of sins-replay as without the columns
"$bin/sins-replay" "$tmp/xsens.csv" -o "$tmp/x0.out" && "$bin/sins-replay" "$tmp/xsens_t.csv" -o "$tmp/x1.out" &&
    cmp -s "$tmp/x0.out" "$tmp/x1.out" && ok "sins-replay: the same bytes with and without the temperature columns" ||
    ko "sins-replay with temperatures differs"
awk -F, 'NR <= 2 { print; next } { printf "%s,%s,%s,%s,%.1f\n", $1, $2, $3, $4, 24.96 }' \
    "$D/mpu9250_six_position/six_position_test_data.csv" > "$tmp/mpu_t.csv"
"$imp" --format mpu-csv --lsb 16384 "$tmp/mpu_t.csv" -o "$tmp/mpu_t.rec" 2> "$tmp/err" &&
    [ "$("$probe" "$tmp/mpu_t.rec" | sed -n 4p | cut -d' ' -f1,2)" = "temps=temp_x,temp_y,temp_z first_temp=2500,2500,2500,0" ] &&
    ok "mpu-csv with a temperature column (25.0 C -> 2500)" || ko "mpu-csv temperature: $(cat "$tmp/err")"

# 5. usage errors exit 2
for args in "" "$tmp/a.mat" "$tmp/a.mat -o" "--bogus 1 $tmp/a.mat -o x" "$tmp/a.mat $tmp/a.mat -o x" \
    "--units rads $tmp/a.mat -o x" "--kind gyro --gyro-units g $tmp/a.mat -o x" "--lsb -3 $tmp/a.mat -o x" \
    "--rate 0 $tmp/a.mat -o x" "--offset 1,2 $tmp/a.mat -o x" "--format xls $tmp/a.mat -o x" \
    "--gyro $tmp/a.mat --kind gyro $tmp/a.mat -o x" "$tmp/nonexistent -o $tmp/x"; do
    # shellcheck disable=SC2086
    "$imp" $args > /dev/null 2>&1
    rc=$?
    [ $rc -eq 2 ] && ok "usage '$args' exits 2" || ko "usage '$args' rc=$rc"
done

check_done

#!/usr/bin/env bash
# sins-sim end to end: byte determinism, --seed, the missing-row fault, the
# truth file, the true calibration (--cal-out) through sins-replay, good
# scenario files with CRLF / BOM / trailing blank lines, the bad-file corpus
# (exit 2, FILE:LINE: reason) and usage errors.
#   test_sim_cli.sh BIN_DIR TEST_DIR
set -uo pipefail
bin=$1
dir=$2
sim=$bin/sins-sim
. "$(dirname "$0")/../lib/check.sh"
base=$dir/good/base.json

# 1. determinism: same scenario and seed give the same bytes; another seed differs
"$sim" "$base" -o "$tmp/a.csv" --truth "$tmp/a.truth" && "$sim" "$base" -o "$tmp/b.csv" --truth "$tmp/b.truth" &&
    cmp -s "$tmp/a.csv" "$tmp/b.csv" && cmp -s "$tmp/a.truth" "$tmp/b.truth" &&
    ok "same scenario and seed: byte-identical recording and truth" || ko "determinism"
"$sim" "$base" -o "$tmp/c.csv" --seed 43 && ! cmp -s "$tmp/a.csv" "$tmp/c.csv" &&
    [ "$(grep -c . "$tmp/a.csv")" = "$(grep -c . "$tmp/c.csv")" ] &&
    ok "--seed 43 changes the noise, not the shape" || ko "--seed"
"$sim" "$base" -o "$tmp/d.csv" --seed 42 && cmp -s "$tmp/a.csv" "$tmp/d.csv" &&
    ok "--seed 42 equals the scenario's own seed 42" || ko "--seed same as scenario"

# 2. the recording: header, 600 samples less the 10 missing rows, t_us jumps by 55 ms there
head -1 "$tmp/a.csv" | grep -qx '# sins-recording v1' && grep -qx '# rate_hz=200' "$tmp/a.csv" &&
    grep -qx 't_us,ax,ay,az,a0,gx,gy,gz,g0' "$tmp/a.csv" && ok "recording v1 header" || ko "header"
rows=$(grep -vc '^[#t]' "$tmp/a.csv")
[ "$rows" = 590 ] && grep -q '^495000,' "$tmp/a.csv" && ! grep -q '^500000,' "$tmp/a.csv" &&
    ! grep -q '^545000,' "$tmp/a.csv" && grep -q '^550000,' "$tmp/a.csv" &&
    ok "missing fault: rows 500000..545000 left out (t_us jumps), 590 rows" || ko "missing rows: $rows"
# truth: every sample, in_rec 0 on the missing ones, the bias step named from 2.2 s
[ "$(wc -l < "$tmp/a.truth")" = 601 ] && [ "$(awk -F, '$8 == 0' "$tmp/a.truth" | wc -l)" = 10 ] &&
    grep -q '^2200000,.*,1,gyro.0:bias_step$' "$tmp/a.truth" && grep -q '^2195000,.*,1,none$' "$tmp/a.truth" &&
    grep -q '^500000,.*,0,row:missing$' "$tmp/a.truth" &&
    awk -F, 'NR > 1 && NR < 200 { d = sqrt($2^2 + $3^2 + $4^2) - 9.80665; if (d * d > 1e-18) bad = 1 } END { exit bad }' "$tmp/a.truth" &&
    ok "truth: 600 rows, missing marked, fault named from its time, |f| = g at rest" || ko "truth"

# 3. the true calibration replays the static part to |a| = g within noise, and
#    the faulty gyro 0 (bias step 80 counts) shows in the gyro residual
"$sim" "$base" -o "$tmp/a.csv" --cal-out "$tmp/true.cal.json" &&
    "$bin/sins-replay" --cal "$tmp/true.cal.json" "$tmp/a.csv" -o "$tmp/a.out" &&
    awk -F, 'NR > 1 && $1 < 1000000 { d = sqrt($2^2 + $3^2 + $4^2) - 9.80665; s += d; n++ }
             NR > 1 && $1 < 2200000 && $1 > 2000000 { if ($9 * $9 > m1) m1 = $9 * $9 }
             NR > 1 && $1 >= 2200000 { r += $9; k++ }
             END { s /= n; r /= k; exit !(s * s < 1e-4 && m1 < 0.0004 && r > 0.080 && r < 0.090) }' "$tmp/a.out" &&
    ok "true calibration: |a|-g ~ 0 at rest; gyro residual jumps by 80 counts / s_0 = 0.085 rad/s at the fault" ||
    ko "true calibration replay"

# 4. good files: CRLF line ends, a byte-order mark, trailing blank lines
sed 's/$/\r/' "$base" > "$tmp/crlf.json"
printf '\xef\xbb\xbf' | cat - "$base" > "$tmp/bom.json"
cat "$base" > "$tmp/blank.json" && printf '\n\n\n' >> "$tmp/blank.json"
for f in crlf bom blank; do
    "$sim" "$tmp/$f.json" -o "$tmp/$f.csv" && cmp -s "$tmp/$f.csv" "$tmp/d.csv" &&
        ok "good scenario ($f) reads like the plain one" || ko "good scenario $f"
done

# 4b. the world (vibration, delays, chip B's own clock): runs, the same bytes twice
w=$(dirname "$base")/world.json
"$sim" "$w" -o "$tmp/w1.csv" --truth "$tmp/w1.truth" && "$sim" "$w" -o "$tmp/w2.csv" &&
    cmp -s "$tmp/w1.csv" "$tmp/w2.csv" && [ "$(grep -vc -e '^#' -e '^t_us' "$tmp/w1.csv")" -eq 2000 ] &&
    ok "world scenario: 2000 rows, deterministic" || ko "world scenario"

# 5. the bad-file corpus: exit 2, FILE:LINE: reason (or FILE: reason for the
#    whole file, line "-"), first on stderr, nothing left at -o
check_bad() { # file line|- reason
    rm -f "$tmp/x.csv"
    "$sim" "$1" -o "$tmp/x.csv" 2> "$tmp/err"
    local rc=$? where="$1:$2: "
    [ "$2" = - ] && where="$1: "
    if [ $rc -eq 2 ] && [[ "$(head -1 "$tmp/err")" == "$where"* ]] && grep -qF -- "$3" "$tmp/err" &&
        [ ! -e "$tmp/x.csv" ] && [ -z "$(ls "$tmp" | grep '\.tmp\.')" ]; then
        ok "bad $(basename "$1"): line $2, $3"
    else
        ko "bad $(basename "$1") rc=$rc want line $2 '$3': $(cat "$tmp/err")"
    fi
}
while read -r name line reason; do
    case "$name" in '#'* | '') continue ;; esac
    check_bad "$dir/bad/$name" "$line" "$reason"
done < "$dir/bad/EXPECTED"
: > "$tmp/empty.json"
check_bad "$tmp/empty.json" - "empty file"
printf '\xef\xbb\xbf' > "$tmp/bom_only.json"
check_bad "$tmp/bom_only.json" - "empty file"
printf ' \n\n' > "$tmp/blank_only.json"
check_bad "$tmp/blank_only.json" 3 "end of file"
printf '{\n  "format": "sins-scenario/1",\n  "rate_hz": 1\0\n}\n' > "$tmp/nul.json"
check_bad "$tmp/nul.json" 3 "NUL byte"
truncate -s 1G "$tmp/huge.json" 2> /dev/null && check_bad "$tmp/huge.json" - "larger than 16 MiB"
printf '{"format": "sins-scenario/1", "rate_hz": 10, "segments": [{"type": "static", "face_up": "+z", "duration_s": %s}]}' \
    "$(head -c 2000000 /dev/zero | tr '\0' '1')" > "$tmp/longline.json"
check_bad "$tmp/longline.json" 1 "too big"
check_bad "$tmp/no-such-file.json" - "cannot open: No such file or directory"
mkdir "$tmp/a_directory.json"
check_bad "$tmp/a_directory.json" - "read error"

# 6. usage errors exit 2
for args in "" "$base" "$base -o" "--seed x $base -o $tmp/u.csv" "--seed -1 $base -o $tmp/u.csv" \
    "--bogus $base -o $tmp/u.csv" "$base $base -o $tmp/u.csv"; do
    # shellcheck disable=SC2086
    "$sim" $args > /dev/null 2>&1
    rc=$?
    [ $rc -eq 2 ] && ok "usage '$args' exits 2" || ko "usage '$args' rc=$rc"
done

check_done

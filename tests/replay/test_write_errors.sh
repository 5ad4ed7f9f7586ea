#!/usr/bin/env bash
# A write error in the middle of a run, for real: every output of the host
# tools is written through a buffer flushed when full, and a failed flush
# must not be lost. Each tool runs with RLIMIT_FSIZE below its output's size
# (ulimit -f, SIGXFSZ ignored so that the write fails with EFBIG instead of
# killing the process) and, where a tmpfs can be mounted, on a full 32 KiB
# file system (ENOSPC). Each case: exit 2, the line "OUT: write error:
# REASON" on stderr, no OUT and no temporary left, an older OUT untouched.
#   test_write_errors.sh BIN_DIR SRC_DIR
set -uo pipefail
bin=$1
src=$2
. "$(dirname "$0")/../lib/check.sh"
rec=$src/tests/data/demo_poses.csv # 2400 rows: 287 KB of sins-replay rows, 44 KB of CAN log

# limited KIB CMD...: CMD with files limited to KIB KiB, SIGXFSZ ignored
limited() {
    local kib=$1
    shift
    (trap '' XFSZ && ulimit -f "$kib" && exec "$@")
}

# failed LABEL REASON OUT... -- CMD...: exit 2, stderr holds "OUT: write error:
# REASON" for the first OUT, and every OUT still holds its older content,
# no OUT.tmp.* anywhere beside them
failed() {
    local label=$1 reason=$2
    shift 2
    local outs=()
    while [ "$1" != -- ]; do outs+=("$1"); shift; done
    shift
    local o
    for o in "${outs[@]}"; do echo "older $o" > "$o"; done
    "$@" > /dev/null 2> "$tmp/err"
    local rc=$? bad=""
    grep -qxF "${outs[0]}: write error: $reason" "$tmp/err" || bad="no '${outs[0]}: write error: $reason' line"
    for o in "${outs[@]}"; do
        [ "$(cat "$o")" = "older $o" ] || bad="$bad; $o was replaced"
        ls "$o".tmp.* > /dev/null 2>&1 && bad="$bad; a temporary of $o is left"
    done
    if [ $rc -eq 2 ] && [ -z "$bad" ]; then
        ok "$label: exit 2, $(head -1 "$tmp/err"), older outputs kept, no temporary"
    else
        ko "$label: rc=$rc $bad: $(head -3 "$tmp/err")"
    fi
}

big='File too large'

# ---- sins-replay: OUT.csv (64 KiB buffer: the second flush fails), --can-out ----
failed "sins-replay OUT.csv beyond 100 KiB" "$big" "$tmp/out.csv" -- \
    limited 100 "$bin/sins-replay" "$rec" -o "$tmp/out.csv"
failed "sins-replay --can-out beyond 20 KiB" "$big" "$tmp/can.log" -- \
    limited 20 "$bin/sins-replay" --can-out "$tmp/can.log" "$rec" -o -
failed "sins-replay OUT.csv and --can-out beyond 20 KiB" "$big" "$tmp/can.log" "$tmp/out.csv" -- \
    limited 20 "$bin/sins-replay" --can-out "$tmp/can.log" "$rec" -o "$tmp/out.csv"
# the same run within the limit writes both (the check can pass)
rm -f "$tmp/out.csv" "$tmp/can.log"
limited 1024 "$bin/sins-replay" --can-out "$tmp/can.log" "$rec" -o "$tmp/out.csv" &&
    [ "$(wc -l < "$tmp/out.csv")" -eq 2401 ] && [ -s "$tmp/can.log" ] &&
    ok "sins-replay within the limit writes both" || ko "sins-replay within the limit"

# ---- sins-sim: the recording (1 MiB buffer), the truth and the true calibration ----
printf '{"format": "sins-scenario/1", "rate_hz": 1000, "segments": [{"type": "static", "face_up": "+z", "duration_s": 30}]}\n' \
    > "$tmp/long.json"
failed "sins-sim REC.csv beyond 512 KiB" "$big" "$tmp/rec.csv" -- \
    limited 512 "$bin/sins-sim" "$tmp/long.json" -o "$tmp/rec.csv"
failed "sins-sim REC, --truth and --cal-out beyond 512 KiB" "$big" "$tmp/rec.csv" "$tmp/truth.csv" "$tmp/cal.json" -- \
    limited 512 "$bin/sins-sim" "$tmp/long.json" -o "$tmp/rec.csv" --truth "$tmp/truth.csv" --cal-out "$tmp/cal.json"
# 20000 rows: 629 KB of recording, 689 KB of truth
printf '{"format": "sins-scenario/1", "rate_hz": 100, "segments": [{"type": "static", "face_up": "+z", "duration_s": 200}]}\n' \
    > "$tmp/slow.json"
failed "sins-sim --truth beyond 650 KiB (the recording fits)" "$big" "$tmp/truth.csv" "$tmp/rec.csv" -- \
    limited 650 "$bin/sins-sim" "$tmp/slow.json" -o "$tmp/rec.csv" --truth "$tmp/truth.csv"
failed "sins-sim --cal-out beyond 1 KiB (the recording to standard output)" "$big" "$tmp/cal.json" -- \
    limited 1 "$bin/sins-sim" "$src/tests/sim/good/base.json" -o - --cal-out "$tmp/cal.json"

# ---- sins-import ----
awk 'BEGIN { for (i = 0; i < 40000; i++) printf "%.3f %d %d %d\n", i / 100, i % 977, -i % 313, 4096 }' > "$tmp/long.mat"
failed "sins-import OUT beyond 256 KiB" "$big" "$tmp/imp.csv" -- \
    limited 256 "$bin/sins-import" "$tmp/long.mat" -o "$tmp/imp.csv"

# ---- sins-calib ----
failed "sins-calib CAL.json beyond 4 KiB" "$big" "$tmp/calib.json" -- \
    limited 4 "$bin/sins-calib" "$rec" -o "$tmp/calib.json"

# ---- a full file system (a 32 KiB tmpfs), where mounting works ----
fs=$tmp/fs
mkdir "$fs"
if mount -t tmpfs -o size=32k tmpfs "$fs" 2> /dev/null; then
    full='No space left on device'
    failed "sins-replay OUT.csv on a full disk" "$full" "$fs/out.csv" -- "$bin/sins-replay" "$rec" -o "$fs/out.csv"
    failed "sins-replay --can-out on a full disk" "$full" "$fs/can.log" -- \
        "$bin/sins-replay" --can-out "$fs/can.log" "$rec" -o -
    failed "sins-sim on a full disk" "$full" "$fs/rec.csv" -- "$bin/sins-sim" "$tmp/long.json" -o "$fs/rec.csv"
    failed "sins-import on a full disk" "$full" "$fs/imp.csv" -- "$bin/sins-import" "$tmp/long.mat" -o "$fs/imp.csv"
    umount "$fs"
else
    echo "SKIP: tools.write_errors the four full-disk cases: cannot mount a tmpfs here (uid $(id -u): needs root)"
fi

check_done

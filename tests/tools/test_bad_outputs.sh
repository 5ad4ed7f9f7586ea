#!/usr/bin/env bash
# No user file ever lost (issue 22 item 3): every tool of BIN_DIR that writes
# a file, with its output in a read-only folder, onto a directory, on a full
# disk, naming its own input, and with a signal mid-run. Each case: exit 2
# (130 or 143 for the signal), every file that was there before (the older
# output, the inputs) byte for byte as it was, and no new file anywhere in
# the case's folders (no partial output, no temporary). A case that cannot
# run here prints `SKIP: reason` (counted by make test's closing list).
#   test_bad_outputs.sh BIN_DIR SRC_DIR
set -uo pipefail
bin=$(cd "$1" && pwd)
src=$2
. "$(dirname "$0")/../lib/check.sh"
mounts=()
cleanup() {
    local m
    for m in "${mounts[@]}"; do umount "$m" 2> /dev/null; done
    rm -rf "$tmp"
}
trap cleanup EXIT
root=0
[ "$(id -u)" -eq 0 ] && root=1

# The inputs, shared by every case (read-only to the tools).
in=$tmp/in
mkdir "$in"
cp "$src/tests/data/demo_poses.csv" "$in/rec.csv"
cp "$src/tests/data/demo_poses.cal.json" "$in/cal.json"
printf '{"format": "sins-scenario/1", "rate_hz": 1000, "segments": [{"type": "static", "face_up": "+z", "duration_s": 20}]}\n' \
    > "$in/short.json"
# long enough for a signal mid-run (sins-sim: 300000 samples; sins-replay: as many rows)
printf '{"format": "sins-scenario/1", "rate_hz": 1000, "segments": [{"type": "static", "face_up": "+z", "duration_s": 300}]}\n' \
    > "$in/long.json"
# a board in its native units (a calibration sins-cal2store admits), and a still recording (--method noise)
printf '{"format": "sins-scenario/1", "rate_hz": 1000, "accel_lsb_per_g": 8192, "gyro_lsb_per_dps": 131, "segments": [{"type": "static", "face_up": "+z", "duration_s": 20}]}\n' \
    > "$in/board.json"
"$bin/sins-sim" "$in/board.json" -o "$in/still.csv" --cal-out "$in/board.cal.json" 2> /dev/null ||
    ko "setup: sins-sim of the board's calibration"
awk 'BEGIN { for (i = 0; i < 20000; i++) printf "%.3f %d %d %d\n", i / 100, i % 977, -i % 313, 4096 }' > "$in/imp.mat"
"$bin/sins-sim" "$in/long.json" -o "$in/long.csv" 2> /dev/null && head -c 40 "$in/long.csv" | grep -q sins-recording ||
    ko "setup: sins-sim of the long recording"

# snap DIR...: every file and its checksum (and every folder), sorted
snap() {
    local d
    for d in "$@"; do
        find "$d" -mindepth 1 -printf '%y %p\n' | sort
        find "$d" -type f -print0 | sort -z | xargs -0 -r sha256sum
    done
}

# expect LABEL RCS OUTDIR -- CMD...: CMD (its outputs in OUTDIR) exits with
# one of RCS (e.g. "2" or "130 143"), leaves OUTDIR and the inputs as they were
expect() {
    local label=$1 rcs=$2 dir=$3
    shift 4
    local before after rc
    before=$(snap "$dir" "$in")
    "$@" > "$tmp/out" 2> "$tmp/err" < /dev/null
    rc=$?
    after=$(snap "$dir" "$in")
    local bad=""
    [[ " $rcs " == *" $rc "* ]] || bad="exit $rc, not $rcs"
    [ "$before" = "$after" ] || bad="$bad; files changed: $(diff <(echo "$before") <(echo "$after") | grep '^[<>]' | head -3 | tr '\n' ' ')"
    grep -q 'Traceback' "$tmp/err" && bad="$bad; a traceback"
    if [ -z "$bad" ]; then
        ok "$label: exit $rc, $(head -1 "$tmp/err" | cut -c1-100), every file as it was, none new"
    else
        ko "$label: $bad: $(head -2 "$tmp/err" | tr '\n' ' ')"
    fi
}

# A case folder with an older output in it: DIR/NAME holds "older NAME".
fresh() { # DIR NAME
    rm -rf "$1"
    mkdir -p "$1"
    echo "older $2" > "$1/$2"
}

# The tools' file outputs: NAME OUTFILE CMD... with @OUT@ for the output.
# (sins-linux needs SocketCAN and a gpio-sim chip to run at all: its refusals
# of a bad output, checked before it opens them, are below; its other cases
# run in the VM suite. sins-can writes a file only from a board: read-cal -o.)
cases=(
    "sins-replay|out.csv|$bin/sins-replay $in/rec.csv -o @OUT@"
    "sins-replay --can-out|can.log|$bin/sins-replay --can-out @OUT@ $in/rec.csv -o -"
    "sins-replay --increments|inc.csv|$bin/sins-replay --increments @OUT@ $in/rec.csv -o -"
    "sins-sim|rec.csv|$bin/sins-sim $in/short.json -o @OUT@"
    "sins-sim --truth|truth.csv|$bin/sins-sim $in/short.json -o - --truth @OUT@"
    "sins-calib six-position|cal.json|$bin/sins-calib $in/rec.csv --method six-position -o @OUT@"
    "sins-import|imp.csv|$bin/sins-import $in/imp.mat -o @OUT@ --rate 100"
    "sins-cal2store|store.bin|$bin/sins-cal2store $in/board.cal.json @OUT@"
    "sins-calib noise|noise.json|$bin/sins-calib $in/still.csv --method noise -o @OUT@"
    "sins-coning --rec|coning.csv|$bin/sins-coning --seconds 5 --quiet --rec @OUT@"
)
run_case() { # CMD-TEMPLATE OUT: the command as words
    local t=${1//@OUT@/$2}
    # shellcheck disable=SC2086
    echo $t
}

# ---- the output onto a directory, and naming its own input ----
for c in "${cases[@]}"; do
    IFS='|' read -r name out tpl <<< "$c"
    d=$tmp/case
    fresh "$d" keep.txt
    mkdir "$d/$out"
    echo kept > "$d/$out/inside.txt"
    read -ra cmd <<< "$(run_case "$tpl" "$d/$out")"
    expect "$name: the output a directory" 2 "$d" -- "${cmd[@]}"
done
for c in "${cases[@]}"; do
    IFS='|' read -r name out tpl <<< "$c"
    case $name in sins-coning*) continue ;; esac # no input file
    # the output names an input: itself, and through a symbolic link (by inode, not by name)
    first_in=$(echo "$tpl" | grep -o "$in/[a-z.]*" | head -1)
    read -ra cmd <<< "$(run_case "$tpl" "$first_in")"
    expect "$name: the output is the input $(basename "$first_in")" 2 "$in" -- "${cmd[@]}"
    ln -sf "$first_in" "$tmp/link"
    read -ra cmd <<< "$(run_case "$tpl" "$tmp/link")"
    expect "$name: the output a link to the input" 2 "$in" -- "${cmd[@]}"
    rm -f "$tmp/link"
done
# sins-calib's other inputs (--base, --positions) and sins-sim's --cal-out
expect "sins-calib noise: -o the --base" 2 "$in" -- \
    "$bin/sins-calib" "$in/rec.csv" --method noise --base "$in/cal.json" -o "$in/cal.json"
expect "sins-sim --cal-out the scenario" 2 "$in" -- "$bin/sins-sim" "$in/short.json" -o - --cal-out "$in/short.json"
expect "sins-linux --out the recording" 2 "$in" -- "$bin/sins-linux" --can vcan0 --gpiochip x --drdy 0 --fault 1 \
    --recording "$in/rec.csv" --out "$in/rec.csv"
mkdir -p "$tmp/ld"
expect "sins-linux --latency-log a directory" 2 "$tmp/ld" -- "$bin/sins-linux" --can vcan0 --gpiochip x --drdy 0 \
    --fault 1 --recording "$in/rec.csv" --latency-log "$tmp/ld"

# ---- a read-only folder, a full disk ----
# ro DIR: a folder the tools cannot write to, holding an older output: as
# root (who writes anywhere a mode allows nothing) a tmpfs remounted read-only.
ro_dir() { # DIR NAME
    if [ $root -eq 1 ]; then
        mkdir -p "$1"
        mount -t tmpfs -o size=1m tmpfs "$1" || return 1
        mounts+=("$1")
        echo "older $2" > "$1/$2"
        mount -o remount,ro "$1" || return 1
    else
        fresh "$1" "$2"
        chmod 555 "$1"
    fi
}
full_dir() { # DIR NAME: a 64 KiB tmpfs filled up, holding an older output
    [ $root -eq 1 ] || return 1
    mkdir -p "$1"
    mount -t tmpfs -o size=64k tmpfs "$1" || return 1
    mounts+=("$1")
    echo "older $2" > "$1/$2"
    dd if=/dev/zero of="$1/filler" bs=4k 2> /dev/null
    return 0
}
n=0
for c in "${cases[@]}"; do
    IFS='|' read -r name out tpl <<< "$c"
    n=$((n + 1))
    d=$tmp/ro$n
    if ro_dir "$d" "$out"; then
        read -ra cmd <<< "$(run_case "$tpl" "$d/$out")"
        expect "$name: the output in a read-only folder" 2 "$d" -- "${cmd[@]}"
    else
        ko "$name: cannot make a read-only folder"
    fi
    d=$tmp/full$n
    if full_dir "$d" "$out"; then
        read -ra cmd <<< "$(run_case "$tpl" "$d/$out")"
        expect "$name: the output on a full disk" 2 "$d" -- "${cmd[@]}"
    else
        echo "SKIP: tools.bad_outputs $name on a full disk: cannot mount a tmpfs (uid $(id -u): needs root)"
    fi
done
# sins-calib --method noise --plot: a bad plot folder keeps the older OUT
fresh "$tmp/np" o.json
echo x > "$tmp/np/notadir"
expect "sins-calib noise --plot onto a file" 2 "$tmp/np" -- \
    "$bin/sins-calib" "$in/still.csv" --method noise -o "$tmp/np/o.json" --plot "$tmp/np/notadir"
if ro_dir "$tmp/npro" keep.txt; then
    fresh "$tmp/np2" o.json
    expect "sins-calib noise --plot into a read-only folder" 2 "$tmp/np2" -- \
        "$bin/sins-calib" "$in/still.csv" --method noise -o "$tmp/np2/o.json" --plot "$tmp/npro/sub"
fi

# ---- a signal mid-run: once the output's temporary exists ----
# sig LABEL SIGNAL DIR OUT CMD...: the tool is sent SIGNAL as soon as DIR
# holds OUT.tmp.*; it must end with 128 + SIGNAL and leave DIR as it was
sig() {
    local label=$1 s=$2 dir=$3 out=$4
    shift 4
    local before after rc i
    before=$(snap "$dir" "$in")
    # a background job of a script starts with SIGINT ignored (and a tool
    # rightly keeps an ignored signal ignored): the default actions restored
    env --default-signal=INT,TERM,HUP "$@" > /dev/null 2> "$tmp/err" < /dev/null &
    local pid=$!
    for ((i = 0; i < 2000; i++)); do
        compgen -G "$dir/$out.tmp.*" > /dev/null && break
        kill -0 $pid 2> /dev/null || break
        sleep 0.01
    done
    local seen=0
    compgen -G "$dir/$out.tmp.*" > /dev/null && seen=1
    kill -"$s" $pid 2> /dev/null
    wait $pid 2> /dev/null
    rc=$?
    after=$(snap "$dir" "$in")
    local want=$((128 + $(kill -l "$s")))
    if [ $seen -eq 1 ] && [ $rc -eq $want ] && [ "$before" = "$after" ]; then
        ok "$label: SIG$s mid-run: exit $rc, the temporary removed, the older output kept"
    else
        ko "$label: SIG$s: temporary seen $seen, exit $rc (want $want), $([ "$before" = "$after" ] && echo "files as they were" || diff <(echo "$before") <(echo "$after") | grep '^[<>]' | head -3 | tr '\n' ' ')"
    fi
}
for s in INT TERM HUP; do
    fresh "$tmp/sg" rec.csv
    sig "sins-sim" $s "$tmp/sg" rec.csv "$bin/sins-sim" "$in/long.json" -o "$tmp/sg/rec.csv"
    fresh "$tmp/sg" out.csv
    sig "sins-replay" $s "$tmp/sg" out.csv "$bin/sins-replay" "$in/long.csv" -o "$tmp/sg/out.csv"
done
fresh "$tmp/sg" can.log
sig "sins-replay --can-out" TERM "$tmp/sg" can.log "$bin/sins-replay" --can-out "$tmp/sg/can.log" "$in/long.csv" -o -
fresh "$tmp/sg" coning.csv
sig "sins-coning --rec" TERM "$tmp/sg" coning.csv "$bin/sins-coning" --seconds 600 --quiet --rec "$tmp/sg/coning.csv"

# ---- sins-board-emu: needs the board image and its venv ----
elf=$src/build/cross/bin/sins-fw.elf
if [ -s "$elf" ] && [ -x "$src/build/venv/bin/python3" ]; then
    # a recording in the board's units (the emulator refuses others before any output)
    "$bin/sins-sim" "$src/tests/board/data/board_clean.scenario.json" -o "$in/board.csv" 2> /dev/null ||
        ko "setup: sins-sim of the board's recording"
    emu=("$bin/sins-board-emu" "$elf" "$in/board.csv")
    d=$tmp/emu
    fresh "$d" can.log
    mkdir "$d/dir"
    expect "sins-board-emu --can-out a directory" 2 "$d" -- "${emu[@]}" --can-out "$d/dir"
    expect "sins-board-emu --report a directory" 2 "$d" -- "${emu[@]}" --can-out "$d/can.log" --report "$d/dir"
    expect "sins-board-emu --can-out the recording" 2 "$in" -- "${emu[@]}" --can-out "$in/board.csv"
    if ro_dir "$tmp/emuro" can.log; then
        expect "sins-board-emu --can-out in a read-only folder" 2 "$tmp/emuro" -- "${emu[@]}" --can-out "$tmp/emuro/can.log"
        expect "sins-board-emu --trace in a read-only folder" 2 "$d" -- "${emu[@]}" --can-out "$d/can.log" --trace "$tmp/emuro/t.txt"
    fi
    if full_dir "$tmp/emufull" can.log; then
        expect "sins-board-emu --can-out on a full disk" 2 "$tmp/emufull" -- "${emu[@]}" --can-out "$tmp/emufull/can.log"
    else
        echo "SKIP: tools.bad_outputs sins-board-emu on a full disk: cannot mount a tmpfs (uid $(id -u): needs root)"
    fi
    fresh "$d" can.log
    sig "sins-board-emu" TERM "$d" can.log "${emu[@]}" --can-out "$d/can.log"
else
    echo "SKIP: tools.bad_outputs sins-board-emu: no $elf (make cross) or no build/venv (scripts/install-deps.sh emu)"
fi

check_done

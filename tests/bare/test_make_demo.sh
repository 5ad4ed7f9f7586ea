#!/usr/bin/env bash
# The README's first command on a bare machine: `make demo` as root on a
# Debian 12 root that has only make, git and ca-certificates (mmdebstrap
# minbase from this machine's Debian mirrors), in a chroot. Fails, never
# skips, where it cannot run (not root, no mmdebstrap, no mirror, a mount).
#   test_make_demo.sh SOURCE_DIR WORK_DIR
# WORK_DIR keeps the root tarball (rebuilt when its options, mirrors or
# mmdebstrap change) and the apt archives; each run unpacks a fresh root,
# clones the committed HEAD of SOURCE_DIR into /root/sins-imu, runs make demo
# there (tests/bare/chroot_run.sh) and checks build/demo/report.txt.
#   BARE_REV=REV    test that commit instead of HEAD
#   BARE_MAKE=T     run `make T` instead (demo or firmware)
#   BARE_KEEP=1     keep the last run's root in WORK_DIR/run/root
set -euo pipefail
src=$1
mkdir -p "$2"
work=$(cd "$2" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
. "$here/../lib/check.sh"
suite=bookworm
include=make,git,ca-certificates
target=${BARE_MAKE:-demo}
run=$work/run
log=$work/last-run.log

cannot() { # the test cannot run here: a failure, with the reason
    echo "FAIL bare: cannot run: $*"
    exit 1
}
safe_rm() { # DIR: removed only when nothing is mounted below it
    local left
    [ -e "$1" ] || return 0
    left=$(awk -v r="$1" '$5 == r || index($5, r "/") == 1 { print $5 }' /proc/self/mountinfo)
    if [ -n "$left" ]; then
        echo "FAIL bare: still mounted below $1, not removed: $left"
        return 1
    fi
    rm -rf --one-file-system "$1"
}
cleanup() {
    local rc=$?
    rm -rf "$tmp"
    if [ "${BARE_KEEP:-0}" != 1 ]; then safe_rm "$run" || rc=1; fi
    exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

case $target in demo | firmware) ;; *) cannot "BARE_MAKE=$target: demo or firmware" ;; esac
[ "$(id -u)" -eq 0 ] || cannot "not root (uid $(id -u)): the chroot and its mounts need root; run ctest as root"
for c in mmdebstrap unshare chroot mount umount flock git tar sha256sum apt-get; do
    command -v "$c" > /dev/null || cannot "'$c' not found (scripts/install-deps.sh test installs mmdebstrap)"
done
exec 9> "$work/lock"
flock -n 9 || cannot "another run holds $work/lock"

# This machine's Debian mirrors for the suite (both sources.list formats, as
# apt reads them), one sources.list line each.
mapfile -t mirrors < <(apt-get indextargets --format '$(REPO_URI) $(RELEASE) $(COMPONENT)' 'Identifier: Packages' |
    awk -v s="$suite" '$3 == "main" && ($2 == s || $2 == s "-updates" || $2 == s "-security") {
        print "deb " $1 " " $2 " main" }' | sort -u)
[ ${#mirrors[@]} -gt 0 ] || cannot "no Debian $suite mirror (main) in /etc/apt/sources.list*"
for m in "${mirrors[@]}"; do
    uri=$(echo "$m" | cut -d' ' -f2)
    hostport=${uri#*://}
    hostport=${hostport%%/*}
    host=${hostport%:*}
    port=80
    [ "$hostport" != "$host" ] && port=${hostport##*:}
    [ "$hostport" = "$host" ] && [ "${uri%%://*}" = https ] && port=443
    timeout 15 bash -c 'exec 3<> "/dev/tcp/$1/$2"' bash "$host" "$port" 2> /dev/null ||
        cannot "no network: cannot connect to the mirror $host:$port ($m)"
done

# The bare root, built once per key.
opts=(--mode=root --variant=minbase "--include=$include" --format=tar)
key=$( (mmdebstrap --version; printf '%s\n' "$suite" "${opts[@]}" "${mirrors[@]}") | sha256sum | cut -c1-16)
roottar=$work/root-$key.tar
if [ ! -s "$roottar" ]; then
    rm -f "$work"/root-*.tar "$work"/root-*.tar.tmp
    echo "bare: building the $suite minbase root ($include) with mmdebstrap"
    t0=$(date +%s)
    mmdebstrap "${opts[@]}" "$suite" "$roottar.tmp" "${mirrors[@]}" > "$work/mmdebstrap.log" 2>&1 || {
        tail -20 "$work/mmdebstrap.log"
        cannot "mmdebstrap failed (log: $work/mmdebstrap.log)"
    }
    mv "$roottar.tmp" "$roottar"
    echo "bare: root built in $(($(date +%s) - t0)) s: $roottar"
else
    echo "bare: cached root $roottar"
fi

# A fresh copy with the committed state of the repository in it.
safe_rm "$run" || cannot "a previous run left mounts below $run"
mkdir -p "$run/root" "$work/apt-archives/partial"
tar -C "$run/root" --numeric-owner -xpf "$roottar"
rev=${BARE_REV:-HEAD}
sha=$(git -C "$src" rev-parse --verify --quiet "$rev^{commit}") || cannot "no commit '$rev' in $src"
clone=/root/sins-imu
git clone -q --no-hardlinks --no-checkout "$src" "$run/root$clone"
git -C "$run/root$clone" cat-file -e "$sha^{commit}" 2> /dev/null || git -C "$run/root$clone" fetch -q "$src" "$sha"
git -C "$run/root$clone" checkout -q --detach "$sha"
echo "bare: testing $(git -C "$run/root$clone" log -1 --format='%h %s')"
cp -L /etc/resolv.conf "$run/root/etc/resolv.conf"

bare=1
for p in cmake gcc g++ python3 pkg-config; do
    [ -e "$run/root/usr/bin/$p" ] && { bare=0; echo "bare: the fresh root has /usr/bin/$p"; }
done
[ $bare -eq 1 ] && ok "fresh root is bare: no cmake, gcc, g++, python3, pkg-config" || ko "fresh root is not bare"

echo "bare: make $target in the chroot (log: $log)"
t0=$(date +%s)
rc=0
unshare --mount --pid --fork --kill-child --propagation private -- \
    "$here/chroot_run.sh" "$run/root" "$work/apt-archives" "$clone" "$target" > "$log" 2>&1 || rc=$?
secs=$(($(date +%s) - t0))
echo "bare: make $target took $secs s, exit $rc"
# the figure (issue 22: make demo on a bare Debian 12 root within 10 minutes,
# installation included): printed, never asserted (a test asserts no time)
inst=$(awk '/^install-deps: installing/ { s = 1 } END { print s + 0 }' "$log")
echo "FIGURE: make $target on a bare Debian 12 root: $secs s wall, installation included (target 600 s; packages installed: $([ "$inst" = 1 ] && echo yes || echo none missing))"
if [ $rc -eq 0 ]; then
    ok "make $target exits 0 in the bare root ($secs s)"
else
    ko "make $target in the bare root exited $rc; the end of $log:"
    tail -40 "$log" | sed 's/^/  | /'
    if grep -q '^install-deps: apt-get install failed' "$log"; then
        for f in "$run/root/tmp/sins-apt-update.log" "$run/root/tmp/sins-apt.log"; do
            [ -s "$f" ] && { echo "  the end of ${f#"$run/root"}:"; tail -15 "$f" | sed 's/^/  | /'; }
        done
    fi
fi
grep -h '^install-deps: installing' "$log" | sed 's/^/bare: /' || true

out=$run/root$clone/build
case $target in
demo)
    r=$out/demo/report.txt
    if [ -s "$r" ] && head -1 "$r" | grep -qx 'sins-imu demo' && grep -q '^1\. Calibration' "$r" &&
        grep -q '^   isolated: accel\.y first at' "$r" &&
        grep -q "^   board's own calibration: both parity checks quiet in the turns" "$r"; then
        cp "$r" "$work/last-report.txt"
        ok "build/demo/report.txt written: calibration, accel.y isolated, the board's own calibration quiet in the turns"
    else
        ko "no complete build/demo/report.txt in the clone ($( [ -e "$r" ] && wc -l < "$r" || echo 0) lines)"
    fi
    for p in poses residual allan_accel allan_gyro residual_vs_temp thermal_fit; do
        [ "$(head -c 8 "$out/demo/$p.png" 2> /dev/null | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] &&
            ok "build/demo/$p.png is a PNG" || ko "build/demo/$p.png missing"
    done
    ;;
firmware)
    [ -s "$out/cross/bin/sins-fw.elf" ] && [ -s "$out/cross/bin/sins-fw.bin" ] &&
        ok "build/cross/bin/sins-fw.elf and .bin built" || ko "no build/cross/bin/sins-fw.elf or .bin"
    ;;
esac
[ "${BARE_KEEP:-0}" = 1 ] && echo "bare: kept the root: $run/root (remove it with rm -rf --one-file-system)"
check_done

#!/usr/bin/env bash
# Runs `make TARGET` as root in DIR of the Debian root ROOT, with /proc, /sys,
# /dev and the apt archive cache (APT_CACHE onto /var/cache/apt/archives)
# mounted, and unmounts all of them on the way out, on failure too.
# test_make_demo.sh starts it as PID 1 of new mount and PID namespaces
# (unshare --mount --pid --fork), so no mount reaches the host's table and no
# process outlives the run.
#   chroot_run.sh ROOT APT_CACHE DIR TARGET
set -euo pipefail
root=$1
cache=$2
dir=$3
target=$4

if [ $$ -ne 1 ]; then
    echo "chroot_run: FAIL: not PID 1 of its own PID namespace (start it with unshare --pid --fork)" >&2
    exit 1
fi

mounted=()
umount_all() {
    local rc=$? i left
    # every process left in this namespace (a daemon the build started)
    kill -s KILL -- -1 2> /dev/null || true
    for ((i = ${#mounted[@]} - 1; i >= 0; i--)); do
        # a killed process may take a moment to let go of its files
        for _ in 1 2 3 4 5; do umount -R "${mounted[i]}" 2> /dev/null && continue 2; sleep 1; done
        if ! umount -R "${mounted[i]}"; then
            echo "chroot_run: FAIL: cannot unmount ${mounted[i]}, detaching it lazily" >&2
            umount -R -l "${mounted[i]}" || true
            rc=1
        fi
    done
    left=$(awk -v r="$root" '$5 == r || index($5, r "/") == 1 { print $5 }' /proc/self/mountinfo)
    if [ -n "$left" ]; then
        echo "chroot_run: FAIL: still mounted: $left" >&2
        rc=1
    fi
    exit "$rc"
}
trap umount_all EXIT

mnt() { # WHERE-IN-ROOT MOUNT-ARGUMENTS...
    local dest=$root$1
    shift
    mkdir -p "$dest"
    if ! mount "$@" "$dest"; then
        echo "chroot_run: FAIL: mount $* $dest" >&2
        exit 1
    fi
    mounted+=("$dest")
}
mnt /proc -t proc -o nosuid,nodev,noexec proc
mnt /sys -t sysfs -o ro,nosuid,nodev,noexec sysfs
mnt /dev --rbind /dev
mnt /var/cache/apt/archives --bind "$cache"

echo "chroot_run: make $target in $dir (chroot $root)" >&2
chroot "$root" /usr/bin/env -i HOME=/root LANG=C.UTF-8 TERM=dumb \
    PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
    /bin/bash -c 'cd "$1" && make "$2"' bash "$dir" "$target"

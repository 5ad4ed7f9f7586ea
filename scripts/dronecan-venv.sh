#!/usr/bin/env bash
# The reference DroneCAN implementation (PyPI `dronecan`, pinned with its
# hash in scripts/dronecan-requirements.txt) in a venv under build/, for the
# DroneCAN tests (tests/can/test_dronecan.py, the VM suite). Idempotent: an
# existing venv with the pinned version is kept.
#   scripts/dronecan-venv.sh [VENV_DIR]      (default build/dronecan-venv)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
venv=${1:-$root/build/dronecan-venv}
req=$root/scripts/dronecan-requirements.txt
want=$(sed -n 's/^dronecan==\([^ ]*\).*/\1/p' "$req")
# The package (with its compiled modules) as one tarball beside the venv,
# for the VM suite: the guest unpacks it into its tmpfs in one read over
# 9p instead of a round trip per file (tests/linux/vm_dronecan.sh).
pkg_tar() {
    site=$(ls -d "$venv"/lib/python3*/site-packages)
    "$venv/bin/python" -c 'import dronecan' 2>/dev/null
    tar -C "$site" -cf "$venv/dronecan-pkg.tar.tmp" dronecan && mv "$venv/dronecan-pkg.tar.tmp" "$venv/dronecan-pkg.tar"
}
if [ -x "$venv/bin/python" ] &&
   [ "$("$venv/bin/python" -c 'import dronecan.version as v; print(v.__version__)' 2>/dev/null)" = "$want" ]; then
    [ -f "$venv/dronecan-pkg.tar" ] || pkg_tar
    exit 0
fi
rm -rf "$venv"
/usr/bin/python3 -m venv "$venv"
"$venv/bin/pip" install -q --disable-pip-version-check --require-hashes -r "$req"
pkg_tar
echo "dronecan-venv: dronecan $want in $venv" >&2

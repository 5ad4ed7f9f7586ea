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
if [ -x "$venv/bin/python" ] &&
   [ "$("$venv/bin/python" -c 'import dronecan.version as v; print(v.__version__)' 2>/dev/null)" = "$want" ]; then
    exit 0
fi
rm -rf "$venv"
/usr/bin/python3 -m venv "$venv"
"$venv/bin/pip" install -q --disable-pip-version-check --require-hashes -r "$req"
echo "dronecan-venv: dronecan $want in $venv" >&2

#!/usr/bin/env bash
# noise.allantools: tests/noise/test_allantools.py in the venv that
# scripts/install-deps.sh test makes (build/venv-allan); fails without it.
#   run_allantools.sh SOURCE_DIR BIN_DIR
py=$1/build/venv-allan/bin/python3
if [ ! -x "$py" ]; then
    echo "FAIL no $py: run scripts/install-deps.sh test (make test does)"
    echo "0 passed, 1 failed"
    exit 1
fi
exec "$py" "$(dirname "$0")/test_allantools.py" "$2"

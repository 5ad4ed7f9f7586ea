#!/usr/bin/env bash
# Installs the Debian 12 packages a make target needs, only those missing.
#   scripts/install-deps.sh TARGET...   (TARGET: test check demo bench firmware vm emu)
# Non-interactive; needs root when something is missing. For emu, test and
# bench it also makes the board emulator's Python venv (build/venv: Unicorn
# and pyelftools pinned in host-sim/board-emu/requirements.txt, from PyPI;
# test and bench add cmsis-svd, host-sim/board-emu/requirements-svd.txt)
# when it is missing or stale.
set -euo pipefail

declare -A PKGS
# base: the host build (`cmake --preset host` configures hal/linux too, hence
# libgpiod-dev) and its scripts; bare: tests/bare (a root made by mmdebstrap).
PKGS[base]="cmake ninja-build gcc g++ make pkg-config perl libgtest-dev libeigen3-dev libjansson-dev libgpiod-dev bc"
PKGS[lint]="cppcheck clang-tidy"
PKGS[cross]="gcc-arm-none-eabi binutils-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm"
PKGS[fuzz]="clang libclang-rt-14-dev"
PKGS[py]="python3 python3-numpy python3-matplotlib python3-can python3-venv"
PKGS[bare]="mmdebstrap mount git"
PKGS[emu]="python3-venv"
PKGS[vm]="qemu-system-x86 busybox-static kmod cpio can-utils python3-can libgpiod-dev gpiod iproute2"
# venv: the venv of PyPI packages Debian lacks (py_venv below; its numpy and
# scipy from Debian)
PKGS[venv]="python3-venv python3-numpy python3-scipy"

want=""
venv=0
for t in "$@"; do
    case "$t" in
    test) want+=" ${PKGS[base]} ${PKGS[lint]} ${PKGS[cross]} ${PKGS[fuzz]} ${PKGS[py]} ${PKGS[vm]} ${PKGS[bare]} ${PKGS[emu]} ${PKGS[venv]}"; venv=1 ;;
    demo) want+=" ${PKGS[base]/libgtest-dev/} ${PKGS[py]}" ;; # the tools only: no test is configured
    check) want+=" ${PKGS[base]} ${PKGS[py]}" ;;
    emu) want+=" ${PKGS[emu]}"; [ "$venv" = 1 ] || venv=emu ;;
    bench) want+=" ${PKGS[base]} ${PKGS[cross]} ${PKGS[py]} ${PKGS[vm]} ${PKGS[emu]}"; venv=1 ;;
    firmware) want+=" ${PKGS[cross]} cmake ninja-build" ;;
    vm) want+=" ${PKGS[vm]}" ;;
    *) echo "install-deps: unknown target '$t'" >&2; exit 2 ;;
    esac
done

# The DroneCAN tests' reference implementation (PyPI, pinned): a venv under
# build/, after the Debian packages (python3-venv).
venv_step() {
    case " $TARGETS " in
    *" test "* | *" vm "*) "$(dirname "$0")/dronecan-venv.sh" ;;
    esac
}
TARGETS="$*"

# PyPI packages Debian lacks, for the tests only: pinned with hashes
# (scripts/requirements-allan.txt) into build/venv-allan, made once.
py_venv() {
    case " $* " in *" test "*) ;; *) return 0 ;; esac
    local root venv
    root=$(cd "$(dirname "$0")/.." && pwd)
    venv=$root/build/venv-allan
    "$venv/bin/python3" -c 'import allantools' 2>/dev/null && return 0
    echo "install-deps: allantools (PyPI, pinned) into $venv" >&2
    rm -rf "$venv" && mkdir -p "$root/build" &&
        /usr/bin/python3 -m venv --system-site-packages "$venv" &&
        "$venv/bin/python3" -m pip install -q --disable-pip-version-check --no-deps --require-hashes \
            -r "$root/scripts/requirements-allan.txt" || {
        echo "install-deps: pip install of scripts/requirements-allan.txt failed" >&2
        exit 1
    }
}

# The one interpreter the tools' Python helpers run (SINS_PYTHON in
# CMakeLists.txt: Debian's own, isolated with -I): after the packages are in,
# it must import what they need, whatever python3 is first on PATH.
SINS_PYTHON=/usr/bin/python3
check_python() {
    case " $TARGETS " in *" test "* | *" demo "* | *" bench "*) ;; *) return 0 ;; esac
    local err
    if ! err=$("$SINS_PYTHON" -I -c 'import matplotlib, numpy, can' 2>&1); then
        echo "install-deps: $SINS_PYTHON -I cannot import matplotlib, numpy and can (python3-matplotlib, python3-numpy, python3-can): ${err##*$'\n'}" >&2
        exit 1
    fi
}

missing=()
for p in $(printf '%s\n' $want | sort -u); do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
        missing+=("$p")
    fi
done
# The board emulator's venv (after the Debian packages, which give
# python3-venv): venv=emu the emulator's packages, venv=1 also the SVD check's.
make_venv() {
    [ "$venv" = 0 ] && return 0
    local root dir want have f
    root=$(cd "$(dirname "$0")/.." && pwd)
    dir=$root/build/venv
    local reqs=("$root/host-sim/board-emu/requirements.txt")
    [ "$venv" = 1 ] && reqs+=("$root/host-sim/board-emu/requirements-svd.txt")
    want=$(cat "${reqs[@]}" | grep -v '^#' | sort -u)
    have=$(grep -v '^#' "$dir/requirements.txt" 2> /dev/null | sort -u || true)
    # up to date when it has every pin wanted (a test venv serves emu too)
    if [ -x "$dir/bin/python3" ] && [ -z "$(comm -23 <(printf '%s\n' "$want") <(printf '%s\n' "$have"))" ]; then
        return 0
    fi
    echo "install-deps: making $dir (pip: $(printf '%s\n' "$want" | grep -v '^#' | tr '\n' ' '))" >&2
    rm -rf "$dir"
    "$SINS_PYTHON" -m venv "$dir"
    for f in "${reqs[@]}"; do
        if ! "$dir/bin/pip" install --disable-pip-version-check -q -r "$f" >/tmp/sins-pip.log 2>&1; then
            echo "install-deps: pip install -r $f failed; see /tmp/sins-pip.log" >&2
            tail -20 /tmp/sins-pip.log >&2
            exit 1
        fi
    done
    printf '%s\n' "$want" > "$dir/requirements.txt"
}

if [ ${#missing[@]} -eq 0 ]; then
    check_python
    make_venv
    venv_step
    py_venv "$@"
    exit 0
fi

if [ "$(id -u)" -ne 0 ]; then
    echo "install-deps: these Debian packages are missing: ${missing[*]}" >&2
    echo "install-deps: run as root, or: sudo apt-get install ${missing[*]}" >&2
    exit 1
fi
echo "install-deps: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
if ! apt-get install -y -q --no-install-recommends "${missing[@]}" >/tmp/sins-apt.log 2>&1; then
    apt-get update -q >/tmp/sins-apt-update.log 2>&1
    apt-get install -y -q --no-install-recommends "${missing[@]}" >/tmp/sins-apt.log 2>&1 || {
        echo "install-deps: apt-get install failed; see /tmp/sins-apt.log" >&2
        tail -20 /tmp/sins-apt.log >&2
        exit 1
    }
fi
check_python
make_venv
venv_step
py_venv "$@"

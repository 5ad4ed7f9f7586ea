#!/usr/bin/env bash
# Static analysis of firmware/ and hal/ with Debian's cppcheck and
# clang-tidy, with what those HALs share: host-sim/ports/ (the recording
# source and the CSV sink) and the recording reader and fd writer of
# host-sim/formats/; cppcheck also reads the MCU images (hal/mcu/ and the
# QEMU test image, tests/qemu/image/). Any finding fails.
#   tests/lint/lint.sh cppcheck|clang-tidy BUILD_DIR
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
tool=$1
build=$2
mapfile -t srcs < <(cd "$root" && { find firmware hal host-sim/ports -name '*.c' -not -path '*/mcu/*';
                                     echo host-sim/formats/rec.c; echo host-sim/formats/fdout.c; } | sort)
mapfile -t mcu < <(cd "$root" && find hal/mcu tests/qemu/image -name '*.c' 2>/dev/null | sort)
cd "$root"
case "$tool" in
cppcheck)
    cppcheck --quiet --error-exitcode=1 --std=c11 --enable=warning,style,performance,portability \
        --inline-suppr --suppress=missingIncludeSystem --suppress=unusedFunction \
        --suppress=constParameterCallback \
        -I firmware/include -I hal -I host-sim/formats/include -I host-sim/ports/include \
        "${srcs[@]}" "${mcu[@]}"
    ;;
clang-tidy)
    checks='-*,bugprone-*,-bugprone-easily-swappable-parameters,-bugprone-reserved-identifier,cert-*,-cert-dcl37-c,-cert-dcl51-cpp,misc-no-recursion,clang-analyzer-*,-clang-analyzer-security.insecureAPI.DeprecatedOrUnsafeBufferHandling,performance-*,readability-misleading-indentation'
    if ! out=$(clang-tidy --quiet -p "$build" --checks="$checks" --warnings-as-errors='*' \
        "${srcs[@]}" 2>&1); then
        printf '%s\n' "$out" | grep -v 'warnings generated' >&2
        exit 1
    fi
    ;;
*) echo "lint.sh: unknown tool $tool" >&2; exit 2 ;;
esac

#!/usr/bin/env bash
# Banned-token scan over the per-sample sources: no floating point, no heap,
# no alloca, no math.h. Comments and string literals are stripped first.
# Exit 1 with FILE:LINE: token for every hit. (VLAs: -Wvla -Werror;
# recursion: clang-tidy misc-no-recursion.)
set -euo pipefail
banned='\b(float|double|long[[:space:]]+double|malloc|calloc|realloc|free|alloca|sbrk|_sbrk|sqrt|sqrtf|pow|powf|fabs|fabsf|printf|sprintf|snprintf)\b|#[[:space:]]*include[[:space:]]*<(math|stdlib|stdio)\.h>|\b[0-9]+\.[0-9]*([eE][-+]?[0-9]+)?[fF]?\b'
status=0
for f in "$@"; do
    # strip /* */ and // comments and "..." strings, keeping line numbers
    hits=$(perl -0777 -pe 's{/\*.*?\*/}{($& =~ tr/\n//) ? "\n" x ($& =~ tr/\n//) : " "}gse; s{//[^\n]*}{}g; s{"(\\.|[^"\\\n])*"}{""}g' "$f" |
        grep -nE "$banned" || true)
    if [ -n "$hits" ]; then
        while IFS= read -r h; do
            echo "$f:${h%%:*}: banned on the per-sample path: ${h#*:}" >&2
        done <<< "$hits"
        status=1
    fi
done
exit $status

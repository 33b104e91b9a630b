#!/usr/bin/env bash
# urdf-corpus.sh DIR: import every DIR/*.urdf with default options
# (flexmill import-urdf compiles the model with libtcc and checks M
# positive definite at a few random states), generate its C (flexmill gen)
# and compile that with tcc; one line per file, then the rate over the
# files that have a moving joint.  Uses FLEXMILL if set, else
# BUILD_DIR/flexmill (default build/).  Exit 0 if every such file passes.
#   PASS  file  ndof DOFs, warnings
#   FAIL  file  stage: the first line of the error
#   SKIP  file  no moving joint (not counted)
set -uo pipefail
dir=${1:-}
if [ -z "$dir" ] || [ ! -d "$dir" ]; then
    echo "usage: $0 DIR   (a directory of .urdf files)" >&2
    exit 2
fi
root=$(cd "$(dirname "$0")/.." && pwd)
fm=${FLEXMILL:-$root/${BUILD_DIR:-build}/flexmill}
if [ ! -x "$fm" ]; then
    echo "$0: no flexmill at $fm (build it, or set FLEXMILL)" >&2
    exit 2
fi
tcc=$(command -v tcc || true)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

pass=0 counted=0
for f in "$dir"/*.urdf; do
    [ -e "$f" ] || continue
    name=$(basename "$f")
    # a moving joint: any joint whose type is not fixed
    moving=$(grep -Eoc 'type *= *"(revolute|continuous|prismatic|floating|planar)"' "$f")
    out="$work/${name%.urdf}"
    mkdir -p "$out"
    if ! "$fm" import-urdf "$f" -o "$out/model.yaml" > /dev/null 2> "$out/import.err"; then
        if [ "$moving" -eq 0 ]; then
            printf 'SKIP  %-28s no moving joint (%s)\n' "$name" \
                "$(grep -v ': note:\|: warning:' "$out/import.err" | head -1 | sed 's/^[^ ]*: //')"
            continue
        fi
        counted=$((counted + 1))
        printf 'FAIL  %-28s import: %s\n' "$name" \
            "$(grep -v ': note:\|: warning:' "$out/import.err" | head -1 | sed 's/^[^ ]*: //')"
        continue
    fi
    counted=$((counted + 1))
    warnings=$(grep -c ': warning:' "$out/import.err")
    if ! "$fm" gen "$out/model.yaml" -o "$out/gen" > /dev/null 2> "$out/gen.err"; then
        printf 'FAIL  %-28s gen: %s\n' "$name" "$(head -1 "$out/gen.err")"
        continue
    fi
    ok=1
    if [ -n "$tcc" ]; then
        for c in "$out"/gen/*.c; do
            if ! "$tcc" -c -I"$out/gen" "$c" -o "$c.o" 2> "$out/tcc.err"; then
                printf 'FAIL  %-28s tcc: %s\n' "$name" "$(head -1 "$out/tcc.err")"
                ok=0
                break
            fi
        done
    fi
    [ $ok -eq 1 ] || continue
    ndof=$(sed -n 's/.*model .*, [0-9]* bodies, \([0-9]*\) DOFs.*/\1/p' "$out/import.err" | tail -1)
    pass=$((pass + 1))
    printf 'PASS  %-28s %s DOFs, %s warning(s)\n' "$name" "${ndof:-?}" "$warnings"
done
if [ $counted -eq 0 ]; then
    echo "no URDF with a moving joint in $dir"
    exit 2
fi
awk -v p=$pass -v n=$counted 'BEGIN { printf "%d of %d files with a moving joint pass (%.1f%%)\n", p, n, 100 * p / n }'
[ $pass -eq $counted ]

#!/usr/bin/env bash
# flexmill import-urdf: usage, exit codes, messages, and the written model
set -u
F=${FM_FLEXMILL:?}
S=${FM_SOURCE_DIR:?}
D=$S/tests/data/models/urdf
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fails=0
check() { # what expected actual
    if [ "$2" != "$3" ]; then echo "FAIL: $1: expected $2, got $3"; fails=$((fails + 1)); fi
}
has() { # what needle file
    if ! grep -qF -- "$2" "$3"; then echo "FAIL: $1: no '$2' in:"; cat "$3"; fails=$((fails + 1)); fi
}

"$F" import-urdf --help > "$T/help" 2>&1; check help 0 $?
has help "usage: flexmill import-urdf" "$T/help"
"$F" import-urdf > /dev/null 2>&1; check "no arguments" 2 $?
"$F" import-urdf "$D/tree.urdf" 2> "$T/err"; check "no -o" 2 $?
has "no -o" "no output given" "$T/err"
"$F" import-urdf "$D/tree.urdf" --frobnicate -o "$T/m.yaml" 2> /dev/null; check "bad option" 2 $?
"$F" import-urdf "$D/tree.urdf" -o 2> /dev/null; check "-o without value" 2 $?

# success: a model that reads back, progress on stderr, nothing on stdout
"$F" import-urdf "$D/tree.urdf" --overlay "$D/overlay.yaml" --tcp tool \
    -o "$T/m.yaml" > "$T/out" 2> "$T/err"; check import 0 $?
check "stdout empty" 0 "$(wc -c < "$T/out")"
has import "7 DOFs (2 actuated), 10 parameters" "$T/err"
has yaml "tcp: {body: tool" "$T/m.yaml"
has yaml "flex: {triaxial: {kz: 100000" "$T/m.yaml"
ls "$T" | grep -q tmp && { echo "FAIL: temporary file left"; fails=$((fails + 1)); }

# bad input: exit 2, file:line:col, the previous output untouched
cp "$T/m.yaml" "$T/before"
"$F" import-urdf "$D/bad_floating.urdf" -o "$T/m.yaml" 2> "$T/err"; check "bad urdf" 2 $?
has "bad urdf" "bad_floating.urdf:27:1: joint 'rail': type 'floating'" "$T/err"
cmp -s "$T/m.yaml" "$T/before"; check "output kept" 0 $?
"$F" import-urdf "$D/tree.urdf" --overlay "$D/bad_overlay_joint.yaml" -o "$T/m.yaml" 2> "$T/err"
check "bad overlay" 2 $?
has "bad overlay" "bad_overlay_joint.yaml:2:1: no joint 'wrist'" "$T/err"
"$F" import-urdf "$T/missing.urdf" -o "$T/m.yaml" 2> "$T/err"; check "missing file" 2 $?
has "missing file" "cannot open" "$T/err"

# the shipped benchmark chain is what the script makes
bash "$S/scripts/make-chain-urdf.sh" 40 > "$T/chain40.urdf"; check script 0 $?
cmp -s "$T/chain40.urdf" "$S/models/chain40.urdf"; check "chain40.urdf current" 0 $?
bash "$S/scripts/make-chain-urdf.sh" 0 > /dev/null 2>&1; check "script usage" 2 $?
"$F" import-urdf "$T/chain40.urdf" -o "$T/c.yaml" 2> "$T/err"; check chain 0 $?
has chain "40 DOFs (40 actuated)" "$T/err"

[ $fails -eq 0 ] && echo "import_urdf: all checks passed"
exit $((fails > 0))

#!/usr/bin/env bash
# flexmill mill: outputs, determinism, exit codes and error positions
set -euo pipefail
fm=${FM_FLEXMILL:?}
src=${FM_SOURCE_DIR:?}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# --help on stdout, exit 0
"$fm" mill --help | grep -q "usage: flexmill mill" || fail "--help"

# bad usage: exit 2
set +e
"$fm" mill >/dev/null 2>&1; [ $? -eq 2 ] || fail "no arguments should exit 2"
"$fm" mill "$src/tests/data/jobs/straight.yaml" --bogus -o "$tmp/x" \
    >/dev/null 2>&1; [ $? -eq 2 ] || fail "unknown option should exit 2"
set -e

# bad input: exit 2 with file:line:col on stderr, no output left behind
sed 's/^  teeth: 2$/  teeth: two/' "$src/tests/data/jobs/straight.yaml" \
    > "$tmp/bad.yaml"
sed -i "s|\.\./\.\./\.\./models|$src/models|" "$tmp/bad.yaml"
set +e
"$fm" mill "$tmp/bad.yaml" -o "$tmp/bad" 2> "$tmp/err"; rc=$?
set -e
[ $rc -eq 2 ] || fail "bad job should exit 2, got $rc"
grep -q "^$tmp/bad.yaml:6:10: expected an integer" "$tmp/err" ||
    fail "bad job message: $(cat "$tmp/err")"
[ ! -e "$tmp/bad/forces.csv" ] || fail "forces.csv written for a bad job"

# a run, twice: identical bytes (summary.json apart from its timings)
for run in a b; do
    "$fm" mill "$src/tests/data/jobs/straight.yaml" -o "$tmp/$run" \
        --progress 2> "$tmp/progress.$run"
done
grep -q "mill: step" "$tmp/progress.a" || fail "no progress on stderr"
for f in forces.csv workpiece.stl workpiece.vtp deviations.csv; do
    [ -s "$tmp/a/$f" ] || fail "$f missing or empty"
    cmp -s "$tmp/a/$f" "$tmp/b/$f" || fail "$f differs between two runs"
done
strip() { sed '/"seconds"/,/}/d' "$1"; }
[ "$(strip "$tmp/a/summary.json")" = "$(strip "$tmp/b/summary.json")" ] ||
    fail "summary.json differs between two runs"
head -1 "$tmp/a/forces.csv" | grep -q "^t,phi,Fx,Fy,Fz,engaged$" ||
    fail "forces.csv header"
# the summary has the expected volume and a removed volume within 0.5%
python3 - "$tmp/a/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
v = s["volume"]
assert abs(v["removed"] / v["expected_ap_ae_L"] - 1) < 0.005, v
assert s["force_convention"].startswith("on the tool")
assert s["surface_error"]["all"]["max_abs"] < 1e-6
PY
# STL: 80-byte header, triangle count, 50 bytes per triangle
n=$(od -An -tu4 -j80 -N4 "$tmp/a/workpiece.stl" | tr -d ' ')
size=$(stat -c %s "$tmp/a/workpiece.stl")
[ "$size" -eq $((84 + 50 * n)) ] || fail "STL size $size for $n triangles"
echo "mill.sh: ok"

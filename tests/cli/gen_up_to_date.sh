#!/usr/bin/env bash
# generated/ is what `flexmill gen` makes today from models/*.yaml, byte for
# byte (run scripts/regen.sh after changing the generator or a model)
set -euo pipefail
src=${FM_SOURCE_DIR:?}
fm=${FM_FLEXMILL:?}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# the command line itself: help, usage errors (2), unwritable output (1)
expect() { # expected-code command...
  local want=$1 rc=0
  shift
  "$@" >/dev/null 2>&1 || rc=$?
  if [ "$rc" -ne "$want" ]; then
    echo "FAIL: '$*' exited $rc, expected $want" >&2
    exit 1
  fi
}
model1="$src/models/$(ls "$src/models" | grep '\.yaml$' | head -1)"
expect 0 "$fm" gen --help
expect 2 "$fm" gen
expect 2 "$fm" gen "$model1" --max-stmts 0
expect 2 "$fm" gen "$model1" --bogus
expect 2 "$fm" gen "$tmp/no-such-model.yaml"
expect 1 "$fm" gen "$model1" -o /proc/flexmill-cannot-write

for m in "$src"/models/*.yaml; do
  "$fm" gen "$m" -o "$tmp" 2>"$tmp/log" || {
    cat "$tmp/log" >&2
    echo "FAIL: flexmill gen $m" >&2
    exit 1
  }
done
rm -f "$tmp/log"

fail=0
for f in "$tmp"/*.c "$tmp"/*.h; do
  name=$(basename "$f")
  if [ ! -f "$src/generated/$name" ]; then
    echo "FAIL: generated/$name is missing (run scripts/regen.sh)" >&2
    fail=1
  elif ! cmp -s "$f" "$src/generated/$name"; then
    echo "FAIL: generated/$name is out of date (run scripts/regen.sh):" >&2
    diff -u "$src/generated/$name" "$f" | head -20 >&2 || true
    fail=1
  fi
done
for f in "$src"/generated/*.c "$src"/generated/*.h; do
  [ -e "$f" ] || continue
  name=$(basename "$f")
  if [ ! -f "$tmp/$name" ]; then
    echo "FAIL: generated/$name has no model in models/ (run scripts/regen.sh)" >&2
    fail=1
  fi
done

# regeneration is deterministic: a second run gives the same bytes
"$fm" gen "$model1" -o "$tmp/again" 2>/dev/null
for f in "$tmp"/again/*; do
  cmp -s "$f" "$tmp/$(basename "$f")" || {
    echo "FAIL: $(basename "$f") differs between two runs" >&2
    fail=1
  }
done
[ $fail -eq 0 ] && echo "generated/ is up to date"
exit $fail

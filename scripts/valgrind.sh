#!/usr/bin/env bash
# Run every cmocka test executable, and the main commands, under valgrind's
# memcheck: any error or leak fails.  Slow (tens of times slower than
# native), so the tests run one valgrind per core; scripts/test.sh runs
# this as its fourth stage.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
command -v valgrind >/dev/null || { echo "valgrind: not installed" >&2; exit 1; }
BUILD_DIR=${BUILD_DIR:-build} bash scripts/build.sh
b=$(cd "${BUILD_DIR:-build}" && pwd)

export FM_SOURCE_DIR=$PWD FM_FLEXMILL=$b/flexmill FM_BINARY_DIR=$b
# valgrind 3.19 cannot execute AVX-512: system-compiled kernels target a
# portable CPU here (a separate cache key, so no native object is reused)
export FLEXMILL_CC_MARCH=x86-64-v2
vg=(valgrind --quiet --error-exitcode=99 --leak-check=full
    --errors-for-leak-kinds=definite,indirect --show-leak-kinds=definite,indirect)

# Shorter workloads where a test offers one (valgrind runs tens of times
# slower): the energy test integrates 0.2 s instead of 2 s, and tests that
# read FM_VALGRIND shrink their simulations.  Nothing is skipped silently:
# the two tests left out below are named with the reason.
export FM_SIM_ENERGY_SECS=0.2 FM_VALGRIND=1
# valgrind executes x87 long double as 64-bit double (a documented
# limitation): test_se3's long-double oracle and test_traj's bit-exact
# node-file round trip (long double unit conversion) cannot hold under it.
# Both run natively and under ASan+UBSan in the other stages.
skip_reason() {
  case $1 in
    test_se3|test_traj) echo "valgrind emulates long double as double" ;;
  esac
}

fail=0 passed=0 failed=0 skipped=0
# one valgrind per core: each runs its process on one thread, so the
# tests' runs are independent and may overlap (their logs are per test)
workers=$(nproc)
res=$(mktemp -d)
vg_test() { # NAME EXE: "clean" or "FAILED" into $res/NAME
  if "${vg[@]}" "$2" >/tmp/fm-valgrind-$1.log 2>&1; then
    echo clean >"$res/$1"
  else
    echo FAILED >"$res/$1"
  fi
}
running=0
for t in "$b"/tests/test_*; do
  [ -x "$t" ] || continue
  name=$(basename "$t")
  why=$(skip_reason "$name")
  if [ -n "$why" ]; then
    echo "valgrind: $name not run: $why" >&2
    skipped=$((skipped + 1))
    continue
  fi
  vg_test "$name" "$t" &
  running=$((running + 1))
  if [ "$running" -ge "$workers" ]; then
    wait -n || true
    running=$((running - 1))
  fi
done
wait
for r in "$res"/*; do
  name=$(basename "$r")
  if [ "$(cat "$r")" = clean ]; then
    echo "valgrind: $name clean" >&2
    passed=$((passed + 1))
  else
    echo "valgrind: $name FAILED (see /tmp/fm-valgrind-$name.log)" >&2
    tail -30 "/tmp/fm-valgrind-$name.log" >&2
    fail=1 failed=$((failed + 1))
  fi
done
rm -rf "$res"
tmp=$(mktemp -d)
run() {
  if "${vg[@]}" "$b/flexmill" "$@" >"$tmp/log" 2>&1; then
    echo "valgrind: flexmill $1 clean" >&2
    passed=$((passed + 1))
  else
    echo "valgrind: flexmill $* FAILED:" >&2
    tail -20 "$tmp/log" >&2
    fail=1 failed=$((failed + 1))
  fi
}
run eval models/tx200.yaml --json
run inspect models/tx200.yaml --stiffness
run gen models/tx200.yaml -o "$tmp/gen"
run import-urdf models/chain40.urdf -o "$tmp/chain40.yaml"
run mill tests/data/jobs/straight.yaml -o "$tmp/mill"
run simulate tests/data/jobs/sim_toolmass_short.yaml -o "$tmp/sim" \
    --backend tcc --no-plots
rm -rf "$tmp"
echo "valgrind: $passed passed, $failed failed, $skipped skipped"
exit $fail

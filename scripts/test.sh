#!/usr/bin/env bash
# Install what is missing, build, and run the whole test suite three ways:
# a normal build, AddressSanitizer + UndefinedBehaviorSanitizer, and
# valgrind's memcheck (uninitialised reads and leaks).  About 8 minutes on
# 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
jobs=$(nproc)

echo "== 1/3 build and test (build/)" >&2
BUILD_DIR=build bash scripts/build.sh
(cd build && ctest --output-on-failure -j"$jobs")

echo "== 2/3 build and test under ASan+UBSan (build-asan/)" >&2
BUILD_DIR=build-asan bash scripts/build.sh -DFM_SANITIZE=ON
(cd build-asan && ASAN_OPTIONS=detect_leaks=1 ctest --output-on-failure -j"$jobs")

echo "== 3/3 the tests and the main commands under valgrind (build/)" >&2
BUILD_DIR=build bash scripts/valgrind.sh

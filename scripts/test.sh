#!/usr/bin/env bash
# Install what is missing, build, and run the whole test suite: once in a
# normal build, once under AddressSanitizer + UndefinedBehaviorSanitizer.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
jobs=$(nproc)

echo "== build and test (build/)" >&2
BUILD_DIR=build bash scripts/build.sh
(cd build && ctest --output-on-failure -j"$jobs")

echo "== build and test under ASan+UBSan (build-asan/)" >&2
BUILD_DIR=build-asan bash scripts/build.sh -DFM_SANITIZE=ON
(cd build-asan && ASAN_OPTIONS=detect_leaks=1 ctest --output-on-failure -j"$jobs")

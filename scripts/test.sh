#!/usr/bin/env bash
# Install what is missing, build, and run the whole test suite four ways:
# a normal build with Debian's reference LAPACK, the same build with
# OpenBLAS as LAPACK and BLAS (generated/ must not depend on which one is
# installed), AddressSanitizer + UndefinedBehaviorSanitizer, and
# valgrind's memcheck (uninitialised reads and leaks).  About 8 minutes on
# 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
jobs=$(nproc)

echo "== 1/4 build and test (build/)" >&2
BUILD_DIR=build bash scripts/build.sh
(cd build && ctest --output-on-failure -j"$jobs")

echo "== 2/4 the same tests with OpenBLAS as LAPACK and BLAS (build/)" >&2
bash scripts/test-openblas.sh build

echo "== 3/4 build and test under ASan+UBSan (build-asan/)" >&2
BUILD_DIR=build-asan bash scripts/build.sh -DFM_SANITIZE=ON
(cd build-asan && ASAN_OPTIONS=detect_leaks=1 ctest --output-on-failure -j"$jobs")

echo "== 4/4 the tests and the main commands under valgrind (build/)" >&2
BUILD_DIR=build bash scripts/valgrind.sh

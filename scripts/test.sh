#!/usr/bin/env bash
# Install what is missing, build, and run the whole test suite four ways,
# plus the threads test under ThreadSanitizer:
# a Release build (what users build) with Debian's reference LAPACK, the same build with
# OpenBLAS as LAPACK and BLAS (generated/ must not depend on which one is
# installed), AddressSanitizer + UndefinedBehaviorSanitizer, and
# valgrind's memcheck (uninitialised reads and leaks); then
# tests/test_threads.c alone under ThreadSanitizer.  About 9 minutes on
# 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
jobs=$(nproc)

# the configuration users build (Release: -O3), warnings as errors here
# only (FM_WERROR is off by default: a user's newer compiler may warn)
echo "== 1/5 build and test, Release (build/)" >&2
BUILD_DIR=build BUILD_TYPE=Release bash scripts/build.sh -DFM_WERROR=ON
(cd build && ctest --output-on-failure -j"$jobs")

echo "== 2/5 the same tests with OpenBLAS as LAPACK and BLAS (build/)" >&2
bash scripts/test-openblas.sh build

echo "== 3/5 build and test under ASan+UBSan, RelWithDebInfo (build-asan/)" >&2
BUILD_DIR=build-asan BUILD_TYPE=RelWithDebInfo bash scripts/build.sh \
    -DFM_SANITIZE=ON -DFM_WERROR=ON
(cd build-asan && ASAN_OPTIONS=detect_leaks=1 ctest --output-on-failure -j"$jobs")

echo "== 4/5 the tests and the main commands under valgrind (build/)" >&2
BUILD_DIR=build bash scripts/valgrind.sh

# threads loading models, milling and copying checkpoints at once: only
# that test and what it links are built (under a minute)
echo "== 5/5 test_threads under ThreadSanitizer (build-tsan/)" >&2
cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFM_TSAN=ON \
    -DFM_WERROR=ON > /dev/null
cmake --build build-tsan -j"$jobs" --target test_threads
(cd build-tsan && TSAN_OPTIONS=halt_on_error=1 ctest --output-on-failure \
    -R '^test_threads$')

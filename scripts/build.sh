#!/usr/bin/env bash
# Configure and build into BUILD_DIR (default build/), as BUILD_TYPE
# (default Release, what users build).  Extra arguments go to cmake, e.g.
# -DFM_SANITIZE=ON or -DFM_WERROR=ON.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${BUILD_DIR:-build}
cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=${BUILD_TYPE:-Release} "$@" >/dev/null
cmake --build "$dir" -j"$(nproc)"

#!/usr/bin/env bash
# Benchmark the generated kernels of every shipped model and of the 40-DOF
# URDF chain, with libtcc and with the system compiler (a fresh cache, so
# that the gcc compile time is measured too).  Output: plain text for the
# report, on stdout.  BUILD_DIR selects the build (default build/).
set -euo pipefail
cd "$(dirname "$0")/.."
fm=${BUILD_DIR:-build}/flexmill
[ -x "$fm" ] || { echo "bench.sh: build first ($fm missing)" >&2; exit 1; }
cache=$(mktemp -d)
trap 'rm -rf "$cache"' EXIT
echo "flexmill bench, $(date -u '+%Y-%m-%d %H:%M UTC'), $(nproc) CPUs, load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "compiler: $(cc --version | head -1)"
for m in models/*.yaml models/chain40.urdf; do
    [ -f "$m" ] || continue
    echo
    echo "== $m"
    "$fm" bench "$m" --backend both --cache-dir "$cache" "$@"
done

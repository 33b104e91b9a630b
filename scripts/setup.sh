#!/usr/bin/env bash
# Install what flexmill needs from Debian, only what is missing.
# Safe to run again; both README commands call it first.
set -euo pipefail

packages=(
  build-essential cmake pkg-config  # compiler, libc headers, build
  libtcc-dev tcc                    # in-memory compilation (libtcc1.a is in tcc)
  libyaml-dev                       # robot models, jobs, materials
  libxml2-dev                       # URDF import
  liblapack-dev                     # dense factorizations
  libsundials-dev                   # time integration (IDA, ARKODE, CVODE)
  libnlopt-dev                      # compensation: L-BFGS
  gnuplot-nox                       # plots (SVG, PNG)
  python3                           # numeric checks in the CLI tests
  libcmocka-dev valgrind            # tests
  g++                               # tests: C++ users of flexmill.h, generated/
  python3-vtk9                      # tests: VTK's reader loads workpiece.vtp
  libopenblas0-pthread              # tests: the suite again with OpenBLAS's
                                    # LAPACK (scripts/test.sh, LD_LIBRARY_PATH)
  locales                           # tests: a decimal-comma locale (below)
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed"; then
    missing+=("$p")
  fi
done
sudo=""
[ "$(id -u)" -ne 0 ] && sudo="sudo"
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi

# tests/test_locale.c reads and writes numbers under LC_NUMERIC=de_DE
# (decimal comma): generate that locale once
if ! locale -a 2>/dev/null | grep -qiE '^de_DE\.utf-?8$'; then
  echo "setup: generating the de_DE.UTF-8 locale (for the tests)" >&2
  $sudo localedef -i de_DE -f UTF-8 de_DE.UTF-8 >&2
fi

# Installing OpenBLAS (ours, or one that libsundials-dev pulls in) makes it
# the system's liblapack.so.3 and libblas.so.3 for every program.  The
# default stays Debian's reference LAPACK, which the benchmarks state they
# ran; scripts/test.sh selects OpenBLAS for one stage with LD_LIBRARY_PATH.
arch=$(gcc -print-multiarch 2>/dev/null || echo x86_64-linux-gnu)
for lib in lapack/liblapack.so.3 blas/libblas.so.3; do
  alt=${lib#*/}-$arch ref=/usr/lib/$arch/$lib
  [ -e "$ref" ] || continue
  now=$(update-alternatives --query "$alt" 2>/dev/null | sed -n 's/^Value: //p')
  if [ -n "$now" ] && [ "$now" != "$ref" ]; then
    echo "setup: $alt pointed at $now; back to the reference $ref" >&2
    $sudo update-alternatives --set "$alt" "$ref" >&2
  fi
done

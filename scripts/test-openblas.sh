#!/usr/bin/env bash
# test-openblas.sh [BUILD_DIR]: run the CTest suite of an existing build
# with OpenBLAS's liblapack.so.3 and libblas.so.3 chosen by LD_LIBRARY_PATH,
# while the system default stays Debian's reference LAPACK (scripts/setup.sh
# keeps it so).  The generated code, its constants folded by the generator,
# must be byte-identical under both (cli_gen_up_to_date), and every numeric
# test must pass under both.  Fails, rather than passing vacuously, if
# OpenBLAS is not installed or the loader does not pick it.
set -euo pipefail
cd "$(dirname "$0")/.."
b=${1:-${BUILD_DIR:-build}}
[ -x "$b/flexmill" ] || { echo "test-openblas: build first ($b/flexmill missing)" >&2; exit 1; }
arch=$(gcc -print-multiarch 2>/dev/null || echo x86_64-linux-gnu)
ob=
for d in openblas-pthread openblas-openmp openblas-serial; do
  if [ -e "/usr/lib/$arch/$d/liblapack.so.3" ]; then ob=/usr/lib/$arch/$d; break; fi
done
[ -n "$ob" ] || { echo "test-openblas: no OpenBLAS liblapack.so.3 under /usr/lib/$arch (scripts/setup.sh installs libopenblas0-pthread)" >&2; exit 1; }
ref=$(readlink -f "/usr/lib/$arch/liblapack.so.3")
case $ref in
  "$ob"/*) echo "test-openblas: the system's liblapack.so.3 is OpenBLAS ($ref): run scripts/setup.sh, which restores the reference" >&2; exit 1 ;;
esac

# every executable that links LAPACK resolves it to OpenBLAS: by the loader's
# table, and at run time (LD_DEBUG=libs lists the libraries it initialises)
n=0
for exe in "$b/flexmill" "$b"/tests/test_*; do
  [ -x "$exe" ] && [ -f "$exe" ] || continue
  # (ldd's output in a variable: grep -q closing the pipe early would make
  # ldd die of SIGPIPE, which pipefail reports as a failure)
  deps=$(ldd "$exe")
  grep -q 'liblapack\.so\.3' <<<"$deps" || continue
  deps=$(LD_LIBRARY_PATH=$ob ldd "$exe")
  if ! grep -q "liblapack\.so\.3 => $ob/liblapack\.so\.3" <<<"$deps"; then
    echo "test-openblas: $exe does not pick $ob/liblapack.so.3:" >&2
    LD_LIBRARY_PATH=$ob ldd "$exe" | grep -E 'lapack|blas' >&2
    exit 1
  fi
  n=$((n + 1))
done
[ $n -ge 2 ] || { echo "test-openblas: only $n executables link LAPACK: nothing would be tested" >&2; exit 1; }
LD_DEBUG=libs LD_LIBRARY_PATH=$ob "$b/flexmill" inspect models/toolmass.yaml --stiffness \
    2>"$b/openblas-ld.log" >/dev/null
if ! grep -q "calling init: $ob/libopenblas" "$b/openblas-ld.log" ||
   ! grep -q "calling init: $ob/liblapack.so.3" "$b/openblas-ld.log"; then
  echo "test-openblas: flexmill did not load OpenBLAS at run time:" >&2
  grep -E 'calling init:.*(lapack|blas)' "$b/openblas-ld.log" >&2 || true
  exit 1
fi
rm -f "$b/openblas-ld.log"
echo "test-openblas: $n executables run OpenBLAS from $ob" >&2

# the tests whose results go through LAPACK or the generated constants
# (the rest of the suite never calls it: stage 1 covers them)
(cd "$b" && LD_LIBRARY_PATH=$ob${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH} ctest --output-on-failure -j"$(nproc)" \
    -R 'gen_up_to_date|test_dyn|test_invariants|test_generated|test_load|test_fused|test_massloop|test_sim|test_stiffness|cli_stiffness|cli_eval|cli_import_urdf|test_urdf')

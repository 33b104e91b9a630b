#!/usr/bin/env bash
# Regenerate generated/ from every models/*.yaml: NAME.c, NAME.h and the
# rigid variant NAME_rigid.c, NAME_rigid.h.  Uses FLEXMILL if set, else
# BUILD_DIR/flexmill (default build/, built if missing).
# tests/cli/gen_up_to_date.sh fails until the committed files match.
set -euo pipefail
cd "$(dirname "$0")/.."
fm=${FLEXMILL:-${BUILD_DIR:-build}/flexmill}
if [ ! -x "$fm" ]; then
  BUILD_DIR=${BUILD_DIR:-build} bash scripts/build.sh
fi
mkdir -p generated
# files of models that no longer exist would linger: start from scratch
tmp=$(mktemp -d generated.tmp.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
for m in models/*.yaml; do
  echo "== $m" >&2
  "$fm" gen "$m" -o "$tmp"
done
rm -f generated/*.c generated/*.h
mv "$tmp"/*.c "$tmp"/*.h generated/
echo "regenerated: $(ls generated | tr '\n' ' ')" >&2

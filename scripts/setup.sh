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
  libcmocka-dev valgrind            # tests
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed"; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "setup: installing ${missing[*]}" >&2
sudo=""
[ "$(id -u)" -ne 0 ] && sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2

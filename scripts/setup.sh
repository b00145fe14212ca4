#!/usr/bin/env bash
# Install the Debian packages the project needs (idempotent: skips what is there), then configure and build.
# Usage: scripts/setup.sh [BUILD_DIR]   (default: build)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}

packages=(cmake g++ make libeigen3-dev libyaml-cpp-dev libsqlite3-dev libhdf5-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev libopenmpi-dev openmpi-bin libxxhash-dev libhwy-dev libboost-dev
  nlohmann-json3-dev hdf5-tools python3-matplotlib python3-numpy
  python3-h5py python3-pandas python3-meshio chromium ffmpeg # these five: rubble show/report, python/
  python3-xxhash # python/rubble checks the snapshot checksums
  lammps) # reads back what rubble export writes (tests/solver/test_export.cpp)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=""
  [[ $(id -u) -ne 0 ]] && sudo_cmd=sudo
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j "$(nproc)"

#!/usr/bin/env bash
# Installs exactly the Debian 12 packages Umbra builds and tests with. Idempotent; run as root (or via sudo).
set -euo pipefail
packages=(
  build-essential cmake ninja-build ccache pkg-config clang-format
  clang libclang-rt-14-dev          # libFuzzer run of the PTU reader (tests/acquisition/fuzz)
  libeigen3-dev libembree-dev libopenexr-dev libceres-dev
  libusb-1.0-0-dev libserialport-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libhdf5-dev libmatio-dev nlohmann-json3-dev libcli11-dev libfmt-dev
  libfftw3-dev libtbb-dev libpng-dev zlib1g-dev
  libcairo2-dev fonts-dejavu-core   # figures (core/figure.h): drawing and the sans font of their text
  pybind11-dev python3-dev python3-numpy python3-pytest   # the Python module (python/, tests/python)
  libopenmpi-dev openmpi-bin                               # UMBRA_MPI: ranks (docs/scaling.md)
  python3-matplotlib                                       # the docs/python.md example, run by tests/python
  python3-h5py python3-yaml                                # tests/python: the native file through tal's reader rules
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"

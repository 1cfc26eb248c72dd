#!/usr/bin/env bash
# Installs everything admix needs from Debian 12 packages. Idempotent; run as root.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libsundials-dev libsuitesparse-dev libboost-math-dev libhdf5-dev
  libgtest-dev libgmock-dev
  libtomlplusplus-dev libcli11-dev libfmt-dev libspdlog-dev
  libgsl-dev librandom123-dev libnanoflann-dev libcgal-dev
  libopenmpi-dev openmpi-bin
  python3-matplotlib python3-h5py python3-numpy
  lammps time
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi

if [ "$(id -u)" -ne 0 ]; then
  echo "setup: missing packages (${missing[*]}); run this script as root" >&2
  exit 1
fi

echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"

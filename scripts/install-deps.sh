#!/usr/bin/env bash
# Installs the Debian packages plydem needs, only when one of them is missing.
set -euo pipefail
packages=(libdeal.ii-dev libgmsh-dev libhdf5-openmpi-dev libeigen3-dev openmpi-bin cmake g++ make numdiff python3 python3-matplotlib)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "plydem: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"

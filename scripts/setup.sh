#!/usr/bin/env bash
# Installs every Debian package sonoservo needs to build, test, fuzz and lint. Idempotent.
# Run as root (or with sudo available). Debian 12.
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config git
  clang clang-tidy clang-format libclang-rt-14-dev
  libsodium-dev libeigen3-dev libyaml-cpp-dev libcli11-dev zlib1g-dev libtinyxml2-dev libopenigtlink-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libmodbus-dev libusb-1.0-0-dev can-utils
  iproute2 procps rt-tests
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "setup: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"

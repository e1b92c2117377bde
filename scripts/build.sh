#!/usr/bin/env bash
# Configures and builds one flavour. Usage: scripts/build.sh [release|asan|fuzz] (default release)
set -euo pipefail
cd "$(dirname "$0")/.."
flavour=${1:-release}
jobs=${JOBS:-$(nproc)}
case "$flavour" in
  release) dir=build; args=(-DCMAKE_BUILD_TYPE=Release) ;;
  asan) dir=build-asan; args=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DSONOSERVO_SANITIZE=ON) ;;
  fuzz) dir=build-fuzz; args=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DSONOSERVO_FUZZ=ON
                              -DCMAKE_CXX_COMPILER=clang++) ;;
  *) echo "unknown flavour $flavour" >&2; exit 2 ;;
esac
cmake -S . -B "$dir" -G Ninja -DSONOSERVO_WERROR=ON "${args[@]}" >/dev/null
cmake --build "$dir" -j "$jobs"

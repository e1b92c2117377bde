#!/usr/bin/env bash
# Builds (warnings as errors) and runs every test. Usage: scripts/test.sh [release|asan]
set -euo pipefail
cd "$(dirname "$0")/.."
flavour=${1:-release}
bash scripts/build.sh "$flavour"
dir=build
[ "$flavour" = asan ] && dir=build-asan
ctest --test-dir "$dir" --output-on-failure -j "${JOBS:-$(nproc)}"

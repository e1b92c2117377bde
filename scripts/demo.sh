#!/usr/bin/env bash
# Builds and runs the embedded default: sonoservo-ctl on its simulated robot, driven over the
# authenticated protocol by scripted goals. Extra arguments go to `sonoservo demo`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh release
exec build/bin/sonoservo demo "$@"

#!/usr/bin/env bash
# Builds and runs the embedded default, everything simulated, no hardware:
#   1. `sonoservo demo`: sonoservo-ctl on its simulated robot driven over the authenticated
#      protocol by scripted goals (startup, home, targets, marker lost, workspace, silent host);
#   2. instrument servoing across processes: `sonoservo sim world` (the controller on the
#      simulated PHANToM, a simulated 3D ultrasound scanner serving volumes over OpenIGTLink)
#      and `sonoservo track live` (tracker and servo) reaching the paper's Table 1 locations;
#   3. probe following across processes: `sonoservo sim world --scene following` (the controller
#      on the simulated 5-DOF arm, a simulated optical tracker over OpenIGTLink, the marker hidden
#      for 2 s) and `sonoservo track follow` (the report's T_GOAL chain) (docs/following.md);
#   4. `sonoservo experiment all --quick`: the seeds' experiments in lock-step simulated time,
#      written as a Markdown report with SVG plots to demo-report/ (docs/experiments.md).
# Extra arguments go to `sonoservo demo`. Exits non-zero if any part fails.
set -euo pipefail
cd "$(dirname "$0")/.."
# SONOSERVO_BIN: run already-built programs from that folder instead of building.
if [ -z "${SONOSERVO_BIN:-}" ]; then bash scripts/build.sh release; fi
bin=${SONOSERVO_BIN:-build/bin}
report=demo-report
mkdir -p "$report"

echo "== 1/4 the controller on the simulated robot, scripted host =="
"$bin/sonoservo" demo "$@"

echo "== 2/4 instrument servoing: simulated scanner → OpenIGTLink → tracker → controller =="
dir=$(mktemp -d)
world_pid=
cleanup() {
  [ -n "$world_pid" ] && kill "$world_pid" 2>/dev/null && wait "$world_pid" 2>/dev/null
  rm -rf "$dir"
}
trap cleanup EXIT
"$bin/sonoservo" sim world --key "$dir/link.key" --ctl-port-file "$dir/ctl.port" \
  --igtl-port 0 --igtl-port-file "$dir/igtl.port" --calibration-out "$dir/registration.yaml" \
  --duration 120 &
world_pid=$!
for _ in $(seq 100); do
  [ -s "$dir/ctl.port" ] && [ -s "$dir/igtl.port" ] && break
  sleep 0.1
done
# The paper's Table 1 locations, in image coordinates (x, y, z) = (paper y, paper z, paper x).
"$bin/sonoservo" track live --key "$dir/link.key" --controller "127.0.0.1:$(cat "$dir/ctl.port")" \
  --igtl "127.0.0.1:$(cat "$dir/igtl.port")" --calibration "$dir/registration.yaml" \
  --target 50,100,28 --target 30,100,48 --target 70,100,48 --target 50,50,48 --dwell 6 \
  --log "$report/track_live.csv"
kill "$world_pid" 2>/dev/null && wait "$world_pid" 2>/dev/null || true
world_pid=

echo "== 3/4 probe following: simulated optical tracker → OpenIGTLink → follower → controller =="
rm -f "$dir/ctl.port" "$dir/igtl.port"
"$bin/sonoservo" sim world --scene following --key "$dir/link.key" \
  --ctl-port-file "$dir/ctl.port" --igtl-port 0 --igtl-port-file "$dir/igtl.port" \
  --calibration-out "$dir/following.yaml" --truth-log "$report/following_truth.csv" \
  --occlude 8,10 --duration 60 &
world_pid=$!
for _ in $(seq 100); do
  [ -s "$dir/ctl.port" ] && [ -s "$dir/igtl.port" ] && break
  sleep 0.1
done
"$bin/sonoservo" track follow --key "$dir/link.key" --controller "127.0.0.1:$(cat "$dir/ctl.port")" \
  --igtl "127.0.0.1:$(cat "$dir/igtl.port")" --calibration "$dir/following.yaml" --duration 20
# sim world prints the true following error when it stops.
kill "$world_pid" 2>/dev/null && wait "$world_pid" 2>/dev/null || true
world_pid=

echo "== 4/4 the seeds' experiments in lock-step simulated time (quick run) =="
"$bin/sonoservo" experiment all --quick --out "$report"
echo "demo report: $report/all.md (plots: $report/*.svg; the live runs: $report/track_live.csv,"
echo "  $report/following_truth.csv)"

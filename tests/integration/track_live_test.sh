#!/usr/bin/env bash
# `sonoservo sim world` + `sonoservo track live` across processes: the real controller on the
# simulated robot, simulated 3D ultrasound over OpenIGTLink on loopback, the tracker servoing to
# image targets; then the tracker is killed mid-motion and the controller's own watchdogs must
# hold the robot, then stop and disable it. Then a 3D Slicer stand-in built only from the
# OpenIGTLink library's classes sends a POINT target to track live's own server while track live
# takes its volumes from sim world as a client. Bad options and files are refused with exit 2 / 1.
# Usage: track_live_test.sh SONOSERVO SONOSERVO_CTL [IGTL_SLICER_PEER]
set -uo pipefail
host=$1
ctl=$2
peer=${3:-}
here=$(cd "$(dirname "$0")" && pwd)
# shellcheck source=test_lib.sh
source "$here/test_lib.sh"
dir=$(mktemp -d)
world_pid=
cleanup() {
  [ -n "$world_pid" ] && kill "$world_pid" 2>/dev/null && wait "$world_pid" 2>/dev/null
  rm -rf "$dir"
}
trap cleanup EXIT

start_world() {  # extra options...
  rm -f "$dir/ctl.port" "$dir/igtl.port" "$dir/ctl.log"
  "$host" sim world --ctl "$ctl" --key "$dir/k.key" --ctl-port-file "$dir/ctl.port" \
    --igtl-port 0 --igtl-port-file "$dir/igtl.port" --calibration-out "$dir/cal.yaml" \
    --ctl-log "$dir/ctl.log" --duration 60 --quiet "$@" >"$dir/world.out" 2>&1 &
  world_pid=$!
  for _ in $(seq 100); do
    [ -s "$dir/ctl.port" ] && [ -s "$dir/igtl.port" ] && return 0
    sleep 0.1
  done
  bad "sim world did not start: $(cat "$dir/world.out")"
  return 1
}
stop_world() {
  kill "$world_pid" 2>/dev/null
  wait "$world_pid" 2>/dev/null
  world_pid=
}
live() {  # extra options...
  "$host" track live --key "$dir/k.key" --controller "127.0.0.1:$(cat "$dir/ctl.port")" \
    --igtl "127.0.0.1:$(cat "$dir/igtl.port")" --calibration "$dir/cal.yaml" "$@"
}

# 1. Two image targets: each reached (tracked error under 1 mm when its dwell ends).
if start_world; then
  out=$(timeout 60 "$host" track live --key "$dir/k.key" \
    --controller "127.0.0.1:$(cat "$dir/ctl.port")" --igtl "127.0.0.1:$(cat "$dir/igtl.port")" \
    --calibration "$dir/cal.yaml" --target 60,95,48 --target 45,80,40 --dwell 10 --quiet 2>&1)
  rc=$?
  errs=$(grep -o 'error [0-9.]* mm when the dwell ended' <<<"$out" | awk '{print $2}')
  n_ok=$(awk '$1 < 1.0 {n++} END {print n+0}' <<<"$errs")
  if [ "$rc" = 0 ] && [ "$n_ok" = 2 ]; then ok "track live reaches both targets ($(echo "$errs" | tr "\n" " "))"
  else bad "track live (exit $rc, errors: $errs): $out; controller: $(grep -E 'fault=|overrun' "$dir/ctl.log" | tail -5)"; fi
  if grep -q 'latency volume → GOAL sent: median' <<<"$out"; then ok "latency reported"
  else bad "no latency line: $out"; fi

  # 2. The tracker dies mid-motion: the controller holds (link-lost), then stops (link-dead).
  live --target 40,70,60 --dwell 30 >"$dir/kill.out" 2>&1 &
  live_pid=$!
  sleep 5
  kill -9 "$live_pid" 2>/dev/null
  wait "$live_pid" 2>/dev/null
  for _ in $(seq 30); do grep -q 'fault=link-dead' "$dir/ctl.log" 2>/dev/null && break; sleep 0.1; done
  if grep -q 'fault=link-lost' "$dir/ctl.log" && grep -q 'fault=link-dead' "$dir/ctl.log"; then
    ok "after the tracker was killed: link-lost (hold), then link-dead (stop)"
  else bad "controller log after the kill: $(tail -20 "$dir/ctl.log"); tracker: $(cat "$dir/kill.out")"; fi
  lost=$(grep -m1 'fault=link-lost' "$dir/ctl.log" | grep -o 'reaction=[a-z-]*')
  dead=$(grep -m1 'fault=link-dead' "$dir/ctl.log" | grep -o 'reaction=[a-z-]*')
  if [ "$lost" = "reaction=hold" ] && [ -n "$dead" ] && [ "$dead" != "reaction=hold" ]; then
    ok "reactions as documented: $lost, $dead"
  else bad "reactions: '$lost' '$dead'"; fi
  stop_world
fi

# 3. Targets from "3D Slicer": track live is a client of sim world (volumes) and a server
#    (--igtl-listen); the library-only peer sends POINT Target (45, 80, 40), which replaces the
#    command line's target, 5 s later TRANSFORM TargetToImage (50, 90, 45), which replaces that,
#    and counts the InstrumentToImage TRANSFORMs sent back.
if [ -n "$peer" ] && start_world; then
  rm -f "$dir/live.port"
  live --target 60,95,48 --dwell 12 --igtl-listen 0 --igtl-port-file "$dir/live.port" --quiet \
    >"$dir/slicer.out" 2>&1 &
  live_pid=$!
  for _ in $(seq 200); do [ -s "$dir/live.port" ] && break; sleep 0.1; done
  if [ -s "$dir/live.port" ]; then
    peer_out=$(timeout 30 "$peer" 127.0.0.1 "$(cat "$dir/live.port")" 45 80 40 10 \
      InstrumentToImage 50 90 45 2>&1)
  else peer_out="no port file"; fi
  for _ in $(seq 300); do kill -0 "$live_pid" 2>/dev/null || break; sleep 0.1; done
  kill "$live_pid" 2>/dev/null
  wait "$live_pid" 2>/dev/null
  out=$(cat "$dir/slicer.out")
  err=$(grep -o 'target 1 (50.0, 90.0, 45.0): error [0-9.]* mm' <<<"$out" | awk '{print $7}')
  if grep -q 'target from OpenIGTLink POINT Target: (45.0, 80.0, 40.0)' <<<"$out" &&
    grep -q 'target from OpenIGTLink TRANSFORM TargetToImage: (50.0, 90.0, 45.0)' <<<"$out" &&
    [ -n "$err" ] && awk -v e="$err" 'BEGIN {exit !(e < 1.0)}'; then
    ok "the POINT, then the TRANSFORM target from the library peer taken; the last reached (error $err mm)"
  else bad "OpenIGTLink targets: $out; peer: $peer_out"; fi
  n=$(grep -o 'peer: [0-9]* InstrumentToImage' <<<"$peer_out" | awk '{print $2}')
  if [ "${n:-0}" -gt 10 ]; then ok "the peer received $n InstrumentToImage transforms"
  else bad "peer: $peer_out"; fi
  stop_world
fi

# 4. Refusals.
expect_exit_with "no target" 2 "no target" "$host" track live --key "$dir/k.key" \
  --calibration "$dir/cal.yaml"
expect_exit_with "port file without a server" 2 "igtl-listen" "$host" track live --key "$dir/k.key" \
  --calibration "$dir/cal.yaml" --target 1,2,3 --igtl-port-file "$dir/p"
expect_exit_with "bad --controller" 2 "HOST:PORT" "$host" track live --key "$dir/k.key" \
  --calibration "$dir/cal.yaml" --target 1,2,3 --controller nowhere
printf 'frames: [Image\n' >"$dir/bad.yaml"
expect_exit_with "bad calibration file" 1 "bad.yaml:" "$host" track live --key "$dir/k.key" \
  --calibration "$dir/bad.yaml" --target 1,2,3
printf '1,2\n' >"$dir/t.csv"
expect_exit_with "bad targets file" 1 "t.csv:1:" "$host" track live --key "$dir/k.key" \
  --calibration "$dir/cal.yaml" --targets-file "$dir/t.csv"
expect_exit_with "sim world without a port board" 1 "port" "$host" sim world --ctl "$ctl" \
  --key "$dir/k.key" --board "$here/../../boards/sim3.yaml" --duration 1

echo "track_live_test: $pass passed, $fail failed"
[ "$fail" = 0 ]

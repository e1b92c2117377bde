#!/usr/bin/env bash
# The demo across three processes: `sonoservo demo` (host), `sonoservo-ctl` and
# `sonoservo sim drives` (the drives), once over CANopen CiA 402 on an SLCAN pty, once over
# Modbus TCP on loopback. The demo's own checks (enable, home, follow five targets within
# 0.5 mm, marker lost, out-of-workspace goal, host watchdogs) must all pass on each bus.
# Usage: bus_demo_test.sh SONOSERVO SONOSERVO_CTL BOARDS_DIR
set -u
here=$(cd "$(dirname "$0")" && pwd)
. "$here/test_lib.sh"
host=$1
ctl=$2
boards=$3
dir=$(mktemp -d /tmp/sonoservo-busdemo-XXXXXX)
sim_pid=""
cleanup() {
  [ -n "$sim_pid" ] && kill "$sim_pid" 2>/dev/null && wait "$sim_pid" 2>/dev/null
  rm -rf "$dir"
}
trap cleanup EXIT

wait_ready() {  # file: up to 10 s
  for _ in $(seq 1 200); do
    [ -s "$1" ] && return 0
    kill -0 "$sim_pid" 2>/dev/null || return 1
    sleep 0.05
  done
  return 1
}

run_bus() {  # name, sim args..., --, ctl args...
  local name=$1
  shift
  local sim_args=() ctl_args=()
  while [ "$1" != "--" ]; do sim_args+=("$1"); shift; done
  shift
  rm -f "$dir/ready"
  # SCHED_FIFO (as root; a warning otherwise): the drives stand in for hardware that a busy
  # computer cannot delay, as the controller's loop (10) and its bus I/O thread (9) are
  # real-time too; below the loop, so they never delay it on a shared core.
  "$host" sim drives --board "$boards/sim3.yaml" --ready-file "$dir/ready" --quiet \
    --rt-priority 9 "${sim_args[@]}" >"$dir/$name-sim.log" 2>&1 &
  sim_pid=$!
  if ! wait_ready "$dir/ready"; then
    bad "$name: sim drives did not become ready: $(cat "$dir/$name-sim.log")"
    return
  fi
  # @READY@ in a controller argument: what the simulator wrote to its ready file (the TCP port).
  local ready
  ready=$(head -n 1 "$dir/ready")
  for a in "$@"; do ctl_args+=("--ctl-arg=${a//@READY@/$ready}"); done
  local out rc
  out=$(timeout 60 "$host" demo --ctl "$ctl" --dwell 1.2 "${ctl_args[@]}" 2>&1)
  rc=$?
  if [ "$rc" = 0 ] && grep -q "checks passed" <<<"$out"; then
    ok "$name: demo passed ($(grep 'checks passed' <<<"$out"))"
  else
    bad "$name: demo exit $rc: $out"
  fi
  kill "$sim_pid" 2>/dev/null
  wait "$sim_pid" 2>/dev/null
  sim_pid=""
}

# The deadlines of sim3 (20 ms drive heartbeat, 10 ms Modbus response) are a real-time
# computer's. Here frames cross the kernel's loopback and pty paths, whose deferred work runs in
# SCHED_OTHER kernel threads (ksoftirqd, the tty flip-buffer worker): on a shared CI computer
# they were late by over 10 ms twice, and the drives were rightly disabled. This test checks the
# closed loop over the buses, not those deadlines, so it gives them 100 ms and 40 ms; the
# timeouts themselves are tested in test_modbus_io and test_canopen (on simulated clocks there)
# and by test_bus_faults.
sed 's/^  drive_heartbeat_ms: 20$/  drive_heartbeat_ms: 100/' "$boards/sim3.yaml" >"$dir/sim3_slack.yaml"
grep -q '^  drive_heartbeat_ms: 100$' "$dir/sim3_slack.yaml" || bad "sim3.yaml: no heartbeat line to relax"
# sim3 on CANopen, homed by the drives' own homing mode (CiA 402 mode 6, method 35).
{ cat "$dir/sim3_slack.yaml"; printf 'canopen:\n  homing: {method: drive, drive_method: 35}\n'; } \
  >"$dir/sim3_canopen.yaml"
{ cat "$dir/sim3_slack.yaml"; printf 'modbus:\n  timeout_ms: 40\n'; } >"$dir/sim3_modbus.yaml"
run_bus canopen-slcan --protocol canopen --slcan-link "$dir/tty" -- \
  --board "$dir/sim3_canopen.yaml" --bus canopen --can "slcan:$dir/tty" --can-log "$dir/can.log"
if [ -s "$dir/can.log" ] && grep -qE '^\([0-9]+\.[0-9]{6}\) [a-z0-9]+ 080#$' "$dir/can.log"; then
  ok "candump log has SYNC frames ($(wc -l <"$dir/can.log") frames)"
else
  bad "candump log missing or without SYNC: $(head -3 "$dir/can.log" 2>/dev/null)"
fi
# Drive homing happened on the wire: an RPDO1 (0x201..0x203) whose mode byte (the 7th) is 6.
if grep -qE '^\([0-9.]+\) [a-z0-9]+ 20[1-3]#[0-9A-F]{12}06$' "$dir/can.log"; then
  ok "drives were switched to homing mode (RPDO1 mode byte 6 in the log)"
else
  bad "no RPDO1 with homing mode in the candump log"
fi
run_bus modbus-tcp --protocol modbus --modbus-listen 127.0.0.1:0 -- \
  --board "$dir/sim3_modbus.yaml" --bus modbus --modbus "127.0.0.1:@READY@"
echo "bus demo: $pass passed, $fail failed"
[ "$fail" = 0 ]

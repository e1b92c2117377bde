#!/usr/bin/env bash
# `sonoservo sim world --scene following` + `sonoservo track follow` across processes: the real
# controller on the simulated 5-DOF arm, a simulated optical tracker on its end effector
# publishing the freehand probe's marker over OpenIGTLink on loopback, and the follower sending
# GOALs through the report's T_GOAL chain. The marker is occluded for 3 s: the follower sends
# target-invalid GOALs and the robot must hold. Then the technician holds the probe still for
# 14 s: the follower sees it and runs an EPT scan on the SENSOR energy readings. B-mode alignment
# runs throughout on the dots it extracts from the two probes' B-mode IMAGEs. Bad options and
# calibrations are refused.
# Usage: track_follow_test.sh SONOSERVO SONOSERVO_CTL
set -uo pipefail
host=$1
ctl=$2
here=$(cd "$(dirname "$0")" && pwd)
# shellcheck source=test_lib.sh
source "$here/test_lib.sh"
dir=$(mktemp -d)
world_pid=
cleanup() {
  [ -n "$world_pid" ] && kill "$world_pid" 2>/dev/null && wait "$world_pid" 2>/dev/null
  if [ -n "${KEEP_DIR:-}" ]; then cp -r "$dir" "$KEEP_DIR"; fi
  rm -rf "$dir"
}
trap cleanup EXIT

# 1. Following with an occlusion 10–13 s into the scan, and a hold at 15–29 s.
"$host" sim world --scene following --ctl "$ctl" --key "$dir/k.key" \
  --ctl-port-file "$dir/ctl.port" --igtl-port 0 --igtl-port-file "$dir/igtl.port" \
  --calibration-out "$dir/cal.yaml" --truth-log "$dir/truth.csv" --occlude 10,13 \
  --hold 15,14 --bmode-images --duration 90 >"$dir/world.out" 2>&1 &
world_pid=$!
for _ in $(seq 100); do
  [ -s "$dir/ctl.port" ] && [ -s "$dir/igtl.port" ] && break
  sleep 0.1
done
if [ -s "$dir/ctl.port" ] && [ -s "$dir/igtl.port" ]; then
  out=$(timeout 80 "$host" track follow --key "$dir/k.key" \
    --controller "127.0.0.1:$(cat "$dir/ctl.port")" --igtl "127.0.0.1:$(cat "$dir/igtl.port")" \
    --calibration "$dir/cal.yaml" --duration 34 --ept --bmode --log "$dir/follow.csv" --quiet 2>&1)
  rc=$?
  kill "$world_pid" 2>/dev/null
  wait "$world_pid" 2>/dev/null
  world_pid=
  goals=$(grep -o '^track follow: [0-9]* goals' <<<"$out" | awk '{print $3}')
  lost=$(grep -o 'marker lost [0-9]* times' <<<"$out" | awk '{print $3}')
  if [ "$rc" = 0 ] && [ "${goals:-0}" -gt 100 ]; then ok "track follow sent $goals goals from marker frames"
  else bad "track follow (exit $rc): $out; world: $(cat "$dir/world.out")"; fi
  if [ "${lost:-0}" -ge 1 ]; then ok "the occlusion was seen ($lost time(s))"
  else bad "no marker loss reported: $out"; fi
  if grep -q 'latency tracker frame → GOAL sent: median' <<<"$out"; then ok "latency reported"
  else bad "no latency line: $out"; fi
  rms=$(grep '^following error (true' "$dir/world.out" | grep -o 'RMS [0-9.]* mm' | awk '{print $2}')
  if [ -n "$rms" ] && awk -v r="$rms" 'BEGIN {exit !(r < 1.5)}'; then
    ok "following error RMS $rms mm (truth, after 3 s, marker seen)"
  else
    modes=$(awk -F, 'NR > 1 {n[$NF]++} END {for (m in n) printf "%s %d, ", m, n[m]}' "$dir/follow.csv")
    bad "following error: $(cat "$dir/world.out"); track follow: $out; modes in the log: $modes"
  fi
  corr=$(grep -o 'EPT: done;.*correction ([-0-9., ]*) mm' <<<"$out" | grep -o '([-0-9., ]*)' | tr -d '() ')
  if [ -n "$corr" ] && awk -F, -v c="$corr" 'BEGIN {split(c, a, ","); exit !(sqrt(a[1]^2 + a[2]^2 + a[3]^2) < 1.5)}'; then
    ok "EPT scanned during the hold: correction ($corr) mm"
  else bad "EPT did not complete: $out"; fi
  used=$(grep -o 'B-mode: [0-9]* image pairs received ([0-9]* IMAGEs, dots extracted), [0-9]* used' \
    <<<"$out" | grep -o '[0-9]* used' | awk '{print $1}')
  images=$(grep -o '([0-9]* IMAGEs, dots extracted)' <<<"$out" | grep -o '[0-9]*')
  if [ "${used:-0}" -gt 100 ] && [ "${images:-0}" -gt 200 ]; then
    ok "B-mode alignment used $used image pairs, dots extracted from $images IMAGEs"
  else bad "B-mode alignment: $out"; fi
  if grep -q 'following error before the hold: RMS' "$dir/world.out"; then ok "error around the hold reported"
  else bad "no before/after-hold line: $(cat "$dir/world.out")"; fi
  moved=$(grep -o 'moved while occluded: [0-9.]* mm' "$dir/world.out" | awk '{print $4}')
  if [ -n "$moved" ] && awk -v m="$moved" 'BEGIN {exit !(m < 0.5)}'; then
    ok "the robot held while the marker was hidden (moved $moved mm)"
  else bad "hold while occluded: $(cat "$dir/world.out")"; fi
else
  bad "sim world --scene following did not start: $(cat "$dir/world.out")"
fi

# 2. Goals outside the workspace: track follow is given the arm's board with the workspace cut
# at x = 625 mm, through the figure of eight (x 589…640 mm). It must hold the robot there
# (target invalid) rather than send goals the controller would refuse: none refused, the robot
# stays in the cut box, and it follows again when the goal is back inside.
sed 's/^  max_mm: \[650, 200, 470\]$/  max_mm: [625, 200, 470]/' "$here/../../boards/arm5.yaml" \
  >"$dir/arm5_cut.yaml"
grep -q 'max_mm: \[625, 200, 470\]' "$dir/arm5_cut.yaml" || bad "arm5.yaml: no workspace line to cut"
rm -f "$dir/ctl.port" "$dir/igtl.port"
"$host" sim world --scene following --ctl "$ctl" --key "$dir/k.key" \
  --ctl-port-file "$dir/ctl.port" --igtl-port 0 --igtl-port-file "$dir/igtl.port" \
  --calibration-out "$dir/cal.yaml" --truth-log "$dir/truth_cut.csv" --duration 40 \
  >"$dir/world_cut.out" 2>&1 &
world_pid=$!
for _ in $(seq 100); do
  [ -s "$dir/ctl.port" ] && [ -s "$dir/igtl.port" ] && break
  sleep 0.1
done
if [ -s "$dir/ctl.port" ] && [ -s "$dir/igtl.port" ]; then
  out=$(timeout 40 "$host" track follow --key "$dir/k.key" --board "$dir/arm5_cut.yaml" \
    --controller "127.0.0.1:$(cat "$dir/ctl.port")" --igtl "127.0.0.1:$(cat "$dir/igtl.port")" \
    --calibration "$dir/cal.yaml" --duration 16 --summary "$dir/cut.yaml" --quiet 2>&1)
  rc=$?
  kill "$world_pid" 2>/dev/null
  wait "$world_pid" 2>/dev/null
  world_pid=
  outside=$(grep -o '^outside_workspace: [0-9]*' "$dir/cut.yaml" 2>/dev/null | awk '{print $2}')
  refusals=$(awk '/^controller:/ {c = 1} c && /^  refusals:/ {print $2; exit}' "$dir/cut.yaml" 2>/dev/null)
  if [ "$rc" = 0 ] && [ "${outside:-0}" -gt 0 ] && [ "${refusals:-1}" = 0 ] &&
    grep -q "outside the board's workspace" <<<"$out"; then
    ok "goals outside the workspace held, none refused ($outside held goals)"
  else bad "outside the workspace (exit $rc, held ${outside:-?}, refusals ${refusals:-?}): $out"; fi
  # The robot's tool point (actual_x, column 7) never past the cut, beyond 1 mm of path lag.
  max_x=$(awk -F, 'NR > 1 && $3 == 1 {if ($7 > m) m = $7} END {printf "%.2f", m}' "$dir/truth_cut.csv")
  if awk -v m="$max_x" 'BEGIN {exit !(m > 600 && m < 626)}'; then
    ok "the robot stayed within the cut workspace (x at most $max_x mm)"
  else bad "robot x reached $max_x mm with the workspace cut at 625 mm"; fi
  # Following again where the goal is inside: the error where the desired x is below 615 mm,
  # 5 s into the scan (past the first hold), 1 s of catching up aside.
  rms_in=$(awk -F, 'NR > 1 && $3 == 1 && $2 > 5 {
      if ($4 >= 625) last_out = $2
      else if ($4 < 615 && $2 > last_out + 1.0) {s += $10 * $10; n++}
    } END {if (n > 0) printf "%.2f", sqrt(s / n); else print "none"}' "$dir/truth_cut.csv")
  if [ "$rms_in" != none ] && awk -v r="$rms_in" 'BEGIN {exit !(r < 2.0)}'; then
    ok "following resumed inside the cut workspace (RMS $rms_in mm where x < 615 mm)"
  else bad "no following inside the cut workspace (RMS $rms_in mm)"; fi
else
  bad "sim world --scene following did not start (cut workspace): $(cat "$dir/world_cut.out")"
fi

# 3. Refusals.
expect_exit_with "EPT step over its range" 2 "ept-step" "$host" track follow --key "$dir/k.key" \
  --calibration "$dir/cal.yaml" --ept --ept-range 1 --ept-step 2
expect_exit_with "bad --igtl" 2 "HOST:PORT" "$host" track follow --key "$dir/k.key" \
  --calibration "$dir/cal.yaml" --igtl nowhere
printf 'transforms:\n  - {from: Tracker, to: EndEffector, matrix: [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}\n' \
  >"$dir/short.yaml"
expect_exit_with "calibration without the phantom link" 1 "short.yaml" "$host" track follow \
  --key "$dir/k.key" --calibration "$dir/short.yaml"
expect_exit_with "track follow on a port robot" 2 "without a port" "$host" track follow \
  --key "$dir/k.key" --calibration "$dir/cal.yaml" \
  --board "$here/../../boards/phantom_premium_1_5.yaml"
expect_exit_with "following scene on a port robot" 1 "without a port" "$host" sim world \
  --scene following --ctl "$ctl" --key "$dir/k.key" \
  --board "$here/../../boards/phantom_premium_1_5.yaml" --duration 1

echo "track_follow_test: $pass passed, $fail failed"
[ "$fail" = 0 ]

#!/usr/bin/env bash
# Command-line behaviour of the real executables: key files, refusals, --help.
# Usage: cli_test.sh SONOSERVO SONOSERVO_CTL
set -u
sonoservo=$1
ctl=$2
dir=$(mktemp -d /tmp/sonoservo-cli-XXXXXX)
trap 'rm -rf "$dir"' EXIT
pass=0
fail=0
ok() { pass=$((pass + 1)); echo "ok: $1"; }
bad() { fail=$((fail + 1)); echo "FAIL: $1"; }
expect_fail_with() {  # name, text expected in stderr, command...
  local name=$1 text=$2
  shift 2
  local out
  if out=$(timeout 10 "$@" 2>&1); then bad "$name (exit 0)"; return; fi
  if grep -qF -- "$text" <<<"$out"; then ok "$name"; else bad "$name: got: $out"; fi
}

"$sonoservo" keygen "$dir/k" >/dev/null && ok "keygen writes a key" || bad "keygen"
mode=$(stat -c %a "$dir/k")
[ "$mode" = 600 ] && ok "key mode 0600" || bad "key mode is $mode"
[ "$(tr -d '\n' <"$dir/k" | wc -c)" = 64 ] && ok "key is 64 hex digits" || bad "key size"
expect_fail_with "keygen refuses to overwrite" "already exists" "$sonoservo" keygen "$dir/k"
"$sonoservo" keygen --force "$dir/k" >/dev/null && ok "keygen --force replaces" || bad "keygen --force"

expect_fail_with "ctl refuses a missing key" "does not exist" "$ctl" --key "$dir/none"
cp "$dir/k" "$dir/open" && chmod 644 "$dir/open"
expect_fail_with "ctl refuses a group/other-readable key" "too open" "$ctl" --key "$dir/open"
printf 'abcd\n' >"$dir/short" && chmod 600 "$dir/short"
expect_fail_with "ctl refuses a wrong-size key" "wrong size" "$ctl" --key "$dir/short"
expect_fail_with "ctl refuses a bad listen address" "--listen" "$ctl" --key "$dir/k" --listen "127.0.0.1:99999"

printf 'name: broken\nid: 1\nbus: teleport\n' >"$dir/broken.yaml"
expect_fail_with "ctl names the board file and line of an error" "broken.yaml:3" "$ctl" --key "$dir/k" --board "$dir/broken.yaml"
expect_fail_with "ctl refuses a missing board" "nope.yaml" "$ctl" --key "$dir/k" --board "$dir/nope.yaml"

if timeout 10 "$ctl" --key "$dir/k" --listen 127.0.0.1:0 --duration 0.3 --quiet; then
  ok "ctl runs for --duration and exits 0"
else
  bad "ctl --duration"
fi

boards=$(dirname "$0")/../../boards
expect_fail_with "ctl refuses a CANopen board without a CAN device" \
  "bus canopen needs canopen.device in the board file or --can" \
  "$ctl" --key "$dir/k" --board "$boards/arm5.yaml" --listen 127.0.0.1:0 --duration 0.3
expect_fail_with "ctl names a missing SLCAN tty" "slcan:$dir/no-such-tty" \
  "$ctl" --key "$dir/k" --board "$boards/arm5.yaml" --can "slcan:$dir/no-such-tty" \
  --listen 127.0.0.1:0 --duration 0.3
expect_fail_with "ctl refuses a bad CAN spec" "unknown kind 'cann'" \
  "$ctl" --key "$dir/k" --board "$boards/arm5.yaml" --can "cann:x" --listen 127.0.0.1:0 \
  --duration 0.3
expect_fail_with "ctl names a Modbus server that is not there" "127.0.0.1:1" \
  "$ctl" --key "$dir/k" --board "$boards/sim3.yaml" --bus modbus --modbus 127.0.0.1:1 \
  --listen 127.0.0.1:0 --duration 0.3
expect_fail_with "ctl refuses --can without the CANopen bus" "--can needs the CANopen bus" \
  "$ctl" --key "$dir/k" --board "$boards/sim3.yaml" --can "slcan:/dev/null" \
  --listen 127.0.0.1:0 --duration 0.3
if timeout 10 "$ctl" --key "$dir/k" --board "$boards/arm5.yaml" --bus sim --listen 127.0.0.1:0 \
  --duration 0.3 --quiet; then
  ok "ctl --bus sim runs the arm5 board on simulated joints"
else
  bad "ctl --bus sim"
fi
expect_fail_with "ctl refuses an unknown --bus" "--bus" "$ctl" --key "$dir/k" --bus teleport

for cmd in "$sonoservo --help" "$sonoservo keygen --help" "$sonoservo demo --help" \
  "$sonoservo sim ft --help" "$ctl --help"; do
  if $cmd >/dev/null 2>&1; then ok "$cmd"; else bad "$cmd"; fi
done
expect_fail_with "unknown subcommand refused" "" "$sonoservo" frobnicate

# Every bad command line exits 2 and names the option (CLI11's own codes are 100+).
expect_exit_2() {  # name, text, command...
  local name=$1 text=$2
  shift 2
  local out rc
  out=$(timeout 10 "$@" 2>&1)
  rc=$?
  if [ "$rc" = 2 ] && grep -qF -- "$text" <<<"$out"; then ok "$name"; else bad "$name: rc $rc: $out"; fi
}
expect_exit_2 "a non-number exits 2" "--depth-axis" "$sonoservo" track file x.mha --depth-axis abc
expect_exit_2 "an unknown option exits 2" "--frobnicate" "$sonoservo" sim volume -o x.mha --frobnicate
expect_exit_2 "ctl: a non-number exits 2" "--period-us" "$ctl" --key "$dir/k" --period-us abc
"$sonoservo" --help >/dev/null && ok "--help exits 0" || bad "--help"

echo "$pass passed, $fail failed"
[ "$fail" = 0 ]

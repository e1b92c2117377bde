#!/usr/bin/env bash
# `sonoservo console` against a real controller (sonoservo-ctl, sim3 board, UDP on loopback):
# scripted menu commands, refusals as sentences, fault events, the interactive any-key stop
# over a pty, bad options and a wrong key. Every wait is bounded.
# Usage: console_test.sh SONOSERVO SONOSERVO_CTL BOARDS_DIR
set -u
sonoservo=$1
ctl=$2
boards=$3
dir=$(mktemp -d /tmp/sonoservo-console-XXXXXX)
ctl_pid=""
cleanup() {
  if [ -n "$ctl_pid" ]; then
    kill "$ctl_pid" 2>/dev/null
    wait "$ctl_pid" 2>/dev/null
  fi
  rm -rf "$dir"
}
trap cleanup EXIT
# shellcheck source=test_lib.sh
. "$(dirname "$0")/test_lib.sh"

"$sonoservo" keygen "$dir/link.key" >/dev/null || { echo "FAIL: keygen"; exit 1; }
"$sonoservo" keygen "$dir/other.key" >/dev/null || { echo "FAIL: keygen"; exit 1; }

# The controller lives at most 60 s whatever happens to this script.
"$ctl" --key "$dir/link.key" --board "$boards/sim3.yaml" --listen 127.0.0.1:0 \
  --port-file "$dir/port" --quiet --overrun-limit 50 --duration 60 &
ctl_pid=$!
for _ in $(seq 1 500); do  # up to 5 s
  [ -s "$dir/port" ] && break
  sleep 0.01
done
port=$(cat "$dir/port" 2>/dev/null)
if [ -z "$port" ]; then
  echo "FAIL: the controller did not start (no port file)"
  exit 1
fi
con=("$sonoservo" console --key "$dir/link.key" --controller "127.0.0.1:$port")
# Every run starts from a known state: whatever the previous console left (idle, holding,
# or a host-link fault after it left), shutdown is accepted, and reset clears what is latched.
prologue=(-c shutdown -c reset -c startup)
# near TEXT PATTERN X Y Z TOL: the first "PATTERN (x, y, z)" or "PATTERN x X y Y z Z" in TEXT
# is within TOL mm of X Y Z.
near() {
  local line nums
  line=$(grep -m1 -F -- "$2" <<<"$1")
  nums=$(grep -oE -- "-?[0-9]+\.[0-9]+" <<<"${line#*"$2"}" | head -3 | tr '\n' ' ')
  [ -n "$nums" ] && awk -v n="$nums" -v x="$3" -v y="$4" -v z="$5" -v t="$6" 'BEGIN {
    split(n, a, " "); d = sqrt((a[1]-x)^2 + (a[2]-y)^2 + (a[3]-z)^2); exit !(d < t) }'
}

# 1. The operator's sequence, scripted: startup, home, position, move, status, accuracy, shutdown.
out=$(timeout 30 "${con[@]}" "${prologue[@]}" -c home -c pos -c "move 10 20 120" -c 7 \
  -c status -c "accuracy 3 10 2" -c shutdown 2>&1)
rc=$?
if [ "$rc" = 0 ]; then ok "scripted sequence exits 0"; else bad "scripted sequence (exit $rc): $out"; fi
grep -q "startup: drives enabled" <<<"$out" && ok "startup enables the drives" || bad "startup: $out"
near "$out" "home: done; tip at" 0 0 100 0.2 && ok "home reaches the home pose" || bad "home: $out"
near "$out" "tip position:" 0 0 100 0.2 && ok "get position prints the tip at home [mm]" ||
  bad "position at home: $out"
moved=$(sed -n '/^> move 10 20 120/,$p' <<<"$out")
near "$moved" "move: done; tip at" 10 20 120 0.2 && ok "move to pose reaches 10 20 120" ||
  bad "move: $out"
near "$moved" "tip position:" 10 20 120 0.2 && ok "7 (get position) prints the new pose" ||
  bad "position after move: $out"
near "$moved" "joints [mm or rad]:" 10 20 120 0.2 && ok "position lists the joints" ||
  bad "joints: $out"
grep -q "control loop: " <<<"$out" && grep -q "link: up, round trip" <<<"$out" &&
  ok "status shows loop statistics and link RTT" || bad "status: $out"
grep -q "repeatability (ISO 9283 RP" <<<"$out" && grep -q "robot-side positioning error" <<<"$out" &&
  ok "accuracy test reports error and repeatability, says no tracker" || bad "accuracy: $out"
err=$(grep -oE "error commanded vs reached: mean [0-9.]+ mm" <<<"$out" | grep -oE "[0-9]+\.[0-9]+")
if [ -n "$err" ] && awk -v e="$err" 'BEGIN { exit !(e < 0.5) }'; then
  ok "accuracy test: mean error $err mm < 0.5 mm"
else
  bad "accuracy mean error '$err'"
fi
grep -q "shutdown: drives disabled" <<<"$out" && ok "shutdown disables the drives" || bad "shutdown: $out"

# 2. A move outside the workspace: refused in a plain sentence, exit 1, the script stops there.
out=$(timeout 30 "${con[@]}" "${prologue[@]}" -c home -c "move 0 0 900" -c status 2>&1)
rc=$?
[ "$rc" = 1 ] && ok "outside-workspace move exits 1" || bad "outside move (exit $rc): $out"
grep -q "refused: the target lies outside the workspace" <<<"$out" &&
  ok "refusal is a plain sentence" || bad "refusal text: $out"
grep -q "> status" <<<"$out" && bad "script went on after the refusal" || ok "script stops at the refusal"

# 3. Commands from a pipe on stdin; a fault event printed as it arrives (follow, no goals).
out=$(printf 'shutdown\nreset\nstartup\n# comment\n\nhome\nfollow\nwait 1\nstop\nreset\nshutdown\n' |
  timeout 30 "${con[@]}" 2>&1)
rc=$?
[ "$rc" = 0 ] && ok "commands from stdin exit 0" || bad "stdin script (exit $rc): $out"
grep -q "This console does not stream goals" <<<"$out" && ok "follow says who streams goals" ||
  bad "follow note: $out"
grep -q "fault raised: no fresh goal from the tracker (hold)" <<<"$out" &&
  ok "async fault event printed in plain words" || bad "fault event: $out"
grep -q "fault reset: done" <<<"$out" && ok "fault reset clears it" || bad "fault reset: $out"

# 4. Interactive on a pty: any key stops a move (STOP sent, robot holds), Ctrl-C stops the next
#    one without leaving, the terminal is back in line mode after each, quit exits 0.
cat >"$dir/pty_drive.py" <<'EOF'
import os, pty, select, sys, time
argv = sys.argv[1:]
pid, fd = pty.fork()
if pid == 0:
    os.execvp(argv[0], argv)
buf = b""
def expect(text, timeout=8.0):
    global buf
    end = time.time() + timeout
    while text.encode() not in buf:
        left = end - time.time()
        if left <= 0:
            sys.stdout.write(buf.decode(errors="replace"))
            print("\nPTY-TIMEOUT waiting for %r" % text)
            os.kill(pid, 9)
            sys.exit(3)
        r, _, _ = select.select([fd], [], [], left)
        if r:
            try:
                chunk = os.read(fd, 4096)
            except OSError:
                chunk = b""
            if not chunk:
                break
            buf += chunk
    i = buf.index(text.encode()) + len(text)
    seen, buf = buf[:i], buf[i:]
    sys.stdout.write(seen.decode(errors="replace"))
    sys.stdout.flush()
def send(s):
    os.write(fd, s.encode())
expect("sonoservo> ")
for cmd in ("shutdown", "reset", "startup", "home"):
    send(cmd + "\n")
    expect("sonoservo> ", 15)
send("move 120 -120 220\n")
expect("press any key to stop")
time.sleep(0.3)
send("x")
expect("sonoservo> ")
send("pos\n")  # echoed by the pty only if line mode and echo came back
expect("sonoservo> ")
send("move -120 120 30\n")
expect("press any key to stop")
time.sleep(0.3)
send("\x03")  # Ctrl-C: SIGINT to the console
expect("sonoservo> ")
send("shutdown\n")
expect("sonoservo> ")
send("q\n")
end = time.time() + 5
status = None
while time.time() < end:
    p, st = os.waitpid(pid, os.WNOHANG)
    if p == pid:
        status = st
        break
    try:
        r, _, _ = select.select([fd], [], [], 0.05)
        if r:
            sys.stdout.write(os.read(fd, 4096).decode(errors="replace"))
    except OSError:
        pass
if status is None:
    os.kill(pid, 9)
    print("\nPTY-EXIT-TIMEOUT")
    sys.exit(4)
print("\nPTY-EXIT %d" % os.waitstatus_to_exitcode(status))
EOF
out=$(timeout 40 python3 "$dir/pty_drive.py" "${con[@]}" --no-menu 2>&1)
rc=$?
[ "$rc" = 0 ] && grep -q "PTY-EXIT 0" <<<"$out" && ok "interactive session on a pty exits 0" ||
  bad "pty session (exit $rc): $out"
grep -q "key pressed: sending STOP" <<<"$out" && ok "a key press during a move sends STOP" ||
  bad "key stop: $out"
grep -qE "stopped: mode (holding|idle)" <<<"$out" && ok "after the key stop the robot holds" ||
  bad "mode after key stop: $out"
grep -q "move: stopped by the operator" <<<"$out" && ok "the move reports it was stopped" ||
  bad "stopped report: $out"
grep -q "sonoservo> pos" <<<"$out" && grep -q "tip position: x" <<<"$out" &&
  ok "line mode and echo restored after the key stop" || bad "terminal restore: $out"
grep -q "interrupted: sending STOP" <<<"$out" && ok "Ctrl-C during a move sends STOP and stays" ||
  bad "Ctrl-C stop: $out"
# The stopped tip is short of the move's target (the 208 mm move takes ~2.6 s; the key came
# after 0.3 s).
tip_x=$(grep -A0 "stopped: mode" <<<"$out" | head -1 | grep -oE "tip at \(-?[0-9.]+" | grep -oE "\-?[0-9.]+$")
if [ -n "$tip_x" ] && awk -v x="$tip_x" 'BEGIN { exit !(x < 110) }'; then
  ok "the robot stopped short of the target (x $tip_x mm)"
else
  bad "stop position '$tip_x': $out"
fi

# 5. Bad options exit 2 and say what is wrong; a wrong key is a clear error, exit 1.
expect_exit_with "missing --key exits 2" 2 "--key" "$sonoservo" console
expect_exit_with "missing key file exits 2" 2 "does not exist" "$sonoservo" console \
  --key "$dir/none.key"
expect_exit_with "bad --controller exits 2" 2 "--controller" "$sonoservo" console \
  --key "$dir/link.key" --controller "127.0.0.1:99999"
expect_exit_with "unknown command exits 2" 2 "unknown command 'frobnicate'" "${con[@]}" \
  -c startup -c frobnicate
expect_exit_with "move without enough numbers exits 2" 2 "move takes X Y Z" "${con[@]}" -c "move 1 2"
expect_exit_with "a non-number argument exits 2" 2 "'ten' is not a finite number" "${con[@]}" \
  -c "move ten 0 100"
expect_exit_with "bad --motion-timeout exits 2" 2 "motion-timeout" "${con[@]}" --motion-timeout -1
expect_exit_with "wrong key: clear error, exit 1" 1 "holds a different key" "$sonoservo" console \
  --key "$dir/other.key" --controller "127.0.0.1:$port" --connect-timeout 1 -c status
expect_exit_with "no controller: clear error, exit 1" 1 "no session with the controller" \
  "$sonoservo" console --key "$dir/link.key" --controller 127.0.0.1:9 --connect-timeout 0.5 -c status

echo "console: $pass passed, $fail failed"
[ "$fail" = 0 ]

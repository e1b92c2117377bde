#!/usr/bin/env bash
# `sonoservo experiment table1 --real-time --quick`: the real processes (sim world: controller,
# simulated scanner over OpenIGTLink; track live) in wall-clock time, two Table 1 locations,
# statistics from the truth log; every row's mean true-tip error must be finite and under a
# generous bound (a loaded machine is slow, not inaccurate). A missing controller is refused.
# Usage: experiment_realtime_test.sh SONOSERVO SONOSERVO_CTL
set -uo pipefail
host=$1
ctl=$2
here=$(cd "$(dirname "$0")" && pwd)
# shellcheck source=test_lib.sh
source "$here/test_lib.sh"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT

# 1. Two locations, short windows: a table with finite figures under 1.5 mm.
out=$(timeout 150 "$host" experiment table1 --real-time --quick --ctl "$ctl" --out "$dir/r" 2>&1)
rc=$?
rows=$(awk '/^### Table 1/ {t=1} t && /^\| \(/ {print}' <<<"$out")
n_rows=$(grep -c . <<<"$rows")
n_good=$(awk -F'|' '{ e = $3 + 0; if ($3 ~ /^ *[0-9]+\.[0-9]+ *$/ && e < 1.5) n++ } END {print n+0}' <<<"$rows")
if [ "$rc" = 0 ] && [ "$n_rows" = 2 ] && [ "$n_good" = 2 ]; then
  ok "real-time table1: 2 locations, mean error under 1.5 mm ($(awk -F'|' '{printf "%s", $3}' <<<"$rows"))"
else bad "real-time table1 (exit $rc, $n_rows rows, $n_good good): $out"; fi
if grep -q 'Table 1: .*(real time)' <<<"$out" && [ -s "$dir/r/table1.md" ] &&
   [ -s "$dir/r/realtime-logs/table1/truth.csv" ]; then ok "labelled real time; report and logs written"
else bad "labels or files: $(ls -R "$dir/r" 2>&1)"; fi

# 2. Refusals: no controller to start.
expect_exit_with "missing sonoservo-ctl" 1 "sonoservo-ctl" "$host" experiment table1 --real-time \
  --quick --ctl "$dir/no/sonoservo-ctl"

echo "experiment_realtime_test: $pass passed, $fail failed"
[ "$fail" = 0 ]

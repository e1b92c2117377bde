#!/usr/bin/env bash
# `sonoservo track accuracy`: refused options exit 2 with a message naming the option; a tiny
# run writes its CSV and prints the target lines; --require-targets exits 3 when one fails.
# Usage: track_accuracy_test.sh SONOSERVO
set -u
sonoservo=$1
dir=$(mktemp -d /tmp/sonoservo-acc-XXXXXX)
trap 'rm -rf "$dir"' EXIT
# shellcheck source=test_lib.sh
. "$(dirname "$0")/test_lib.sh"

acc="$sonoservo track accuracy"
expect_exit_with "--noise abc refused" 2 "--noise" $acc --noise abc
expect_exit_with "--noise 1,,2 refused" 2 "--noise" $acc --noise 1,,2
expect_exit_with "--noise out of range refused" 2 "--noise" $acc --noise 50
expect_exit_with "--method x refused" 2 "--method" $acc --method x
expect_exit_with "--trials 0 refused" 2 "--trials" $acc --trials 0
expect_exit_with "--frames-per-segment 0 refused" 2 "--frames-per-segment" $acc --frames-per-segment 0
expect_exit_with "--jobs 0 refused" 2 "--jobs" $acc --jobs 0
expect_exit_with "--csv in a missing folder refused" 2 "--csv" $acc --csv "$dir/none/a.csv"

expect_exit_with "tiny run prints the targets" 0 "target ≥1000 trials" \
  $acc --trials 3 --frames-per-segment 3 --method paper --csv "$dir/a.csv" --quiet
rows=$(wc -l <"$dir/a.csv")
[ "$rows" = 4 ] && ok "CSV: header and one row per volume" || bad "CSV has $rows lines"
head -1 "$dir/a.csv" | grep -q "^noise,segment,location,frame" && ok "CSV header" || bad "CSV header"
expect_exit_with "--require-targets exits 3 on a failed target" 3 "FAIL" \
  $acc --trials 2 --frames-per-segment 2 --require-targets --quiet

if $acc --help >/dev/null 2>&1; then ok "track accuracy --help"; else bad "track accuracy --help"; fi

echo "$pass passed, $fail failed"
[ "$fail" = 0 ]

#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan+UBSan) and runs each for a bounded time on a copy of
# its seed corpus. Usage: scripts/fuzz.sh [seconds per target] (default 60)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
bash scripts/build.sh fuzz
work=$(mktemp -d /tmp/sonoservo-fuzz-XXXXXX)
trap 'rm -rf "$work"' EXIT
status=0
for t in fuzz_datagram fuzz_stream fuzz_semantic fuzz_slcan fuzz_canopen; do
  mkdir -p "$work/$t"
  cp tests/fuzz/corpus/"$t"/* "$work/$t"/
  echo "fuzz: $t for ${seconds}s"
  if ! build-fuzz/bin/$t -max_total_time="$seconds" -max_len=600 -timeout=10 \
      -artifact_prefix="$work/$t-" -print_final_stats=1 "$work/$t" 2>"$work/$t.log"; then
    status=1
    tail -n 40 "$work/$t.log"
    mkdir -p fuzz-artifacts && cp "$work/$t"-* fuzz-artifacts/ 2>/dev/null || true
    echo "fuzz: $t FAILED (crash input copied to fuzz-artifacts/)"
  else
    grep -E "stat::number_of_executed_units|cov:" "$work/$t.log" | tail -n 2
  fi
done
exit $status

# Shared helpers of the integration scripts (sourced): pass/fail counters and exit-code checks.
pass=0
fail=0
ok() { pass=$((pass + 1)); echo "ok: $1"; }
bad() { fail=$((fail + 1)); echo "FAIL: $1"; }
expect_exit_with() {  # name, exit code, text expected in the output, command...
  local name=$1 code=$2 text=$3
  shift 3
  local out rc
  out=$(timeout 30 "$@" 2>&1)
  rc=$?
  if [ "$rc" != "$code" ]; then bad "$name (exit $rc, expected $code): $out"; return; fi
  if grep -qF -- "$text" <<<"$out"; then ok "$name"; else bad "$name: got: $out"; fi
}

#!/usr/bin/env bash
# clang-format check and clang-tidy over the project's sources (needs build/compile_commands.json).
set -euo pipefail
cd "$(dirname "$0")/.."
mapfile -t files < <(git ls-files '*.cpp' '*.hpp')
clang-format --dry-run --Werror "${files[@]}"
echo "lint: clang-format clean (${#files[@]} files)"
[ -f build/compile_commands.json ] || bash scripts/build.sh release
mapfile -t tidy < <(git ls-files 'protocol/*.cpp' 'firmware/*.cpp' 'host/*.cpp')
# One clang-tidy per file, as many at a time as there are jobs; any finding fails the run.
printf '%s\n' "${tidy[@]}" | xargs -P "${JOBS:-$(nproc)}" -n 1 clang-tidy -p build --quiet 2>/dev/null
echo "lint: clang-tidy clean (${#tidy[@]} files)"

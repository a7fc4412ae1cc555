#!/usr/bin/env bash
# Runs every suite, keeps going after a failure, prints a summary, exits non-zero if any failed.
set -uo pipefail
cd "$(dirname "$0")/.."
mkdir -p test-artifacts

names=(); results=()
suite() {
  local name="$1"; shift
  echo "=== $name: $*"
  local start=$SECONDS
  # A missing tool or header fails the suite with the Debian package to install, not a compiler error.
  if bash scripts/suite-needs.sh "$name" && "$@"; then results+=("pass"); else results+=("FAIL"); fi
  names+=("$name ($((SECONDS - start)) s)")
}

suite python        .venv/bin/python -m pytest server/tests -q -p no:cacheprovider
suite typescript    bash -c 'cd web && npx tsc --noEmit && npx vitest run'
suite cpp-host      ctest --test-dir build/firmware --output-on-failure
suite cpp-cross     bash -c "bash firmware/cross/build.sh && bash firmware/lib/frame_spec/cross_build.sh"
suite conformance   tests/conformance/run
suite browser       tests/e2e/run.sh

passed=0; failed=0
echo "=== summary"
for i in "${!names[@]}"; do
  echo "  ${results[$i]}  ${names[$i]}"
  if [ "${results[$i]}" = pass ]; then passed=$((passed + 1)); else failed=$((failed + 1)); fi
done
echo "suites: $passed passed, $failed failed"
[ "$failed" -eq 0 ]

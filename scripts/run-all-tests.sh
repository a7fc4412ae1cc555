#!/usr/bin/env bash
# Runs every suite, keeps going after a failure, prints a summary, exits non-zero if any failed.
# A suite that exits 77 could not run here (e.g. no Arduino SDK): counted as skipped, not passed.
set -uo pipefail
cd "$(dirname "$0")/.."
mkdir -p test-artifacts

names=(); results=()
suite() {
  local name="$1"; shift
  echo "=== $name: $*"
  local start=$SECONDS
  # A missing tool or header fails the suite with the Debian package to install, not a compiler error.
  local rc=0
  bash scripts/suite-needs.sh "$name" || rc=1
  # Each suite's output is kept so the summary can repeat a failure's lines: CI shows the tail only.
  if [ "$rc" -eq 0 ]; then "$@" 2>&1 | tee "test-artifacts/suite-$name.log"; rc=${PIPESTATUS[0]}; fi
  if [ "$rc" -eq 0 ]; then results+=("pass"); elif [ "$rc" -eq 77 ]; then results+=("SKIP"); else results+=("FAIL"); fi
  names+=("$name ($((SECONDS - start)) s)")
}

suite python        .venv/bin/python -m pytest server/tests bench/tests bench/blind2/tests -q -p no:cacheprovider
suite typescript    bash -c 'cd web && npx tsc --noEmit && npx vitest run'
suite cpp-host      ctest --test-dir build/firmware --output-on-failure
suite cpp-cross     bash -c "bash firmware/cross/build.sh --run && bash firmware/lib/frame_spec/cross_build.sh"
suite arduino-sdk   bash firmware/arduino/sdk_check.sh
suite conformance   tests/conformance/run
suite browser       tests/e2e/run.sh
suite browser-bt    tests/e2e/emulation/run.sh   # the capture page on Chromium's own Web Bluetooth

passed=0; failed=0; skipped=0
for i in "${!names[@]}"; do
  [ "${results[$i]}" = "FAIL" ] || continue
  name="${names[$i]%% *}"
  echo "=== $name failed: its failure lines (whole log: test-artifacts/suite-$name.log)"
  grep -n -i -E "fail|error|not ok|assert|timeout|✗" "test-artifacts/suite-$name.log" 2>/dev/null | grep -v -E "^[0-9]+:.* 0 failed" | tail -40
done
echo "=== summary"
for i in "${!names[@]}"; do
  echo "  ${results[$i]}  ${names[$i]}"
  case "${results[$i]}" in
    pass) passed=$((passed + 1)) ;;
    SKIP) skipped=$((skipped + 1)) ;;
    *) failed=$((failed + 1)) ;;
  esac
done
echo "suites: $passed passed, $failed failed, $skipped skipped"
[ "$failed" -eq 0 ]

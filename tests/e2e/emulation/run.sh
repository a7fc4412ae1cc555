#!/usr/bin/env bash
# The capture page through Chromium's own Web Bluetooth stack (DevTools BluetoothEmulation):
#   tests/e2e/emulation/run.sh                       every scenario
#   E2E_ONLY="idle drop,refused" tests/e2e/emulation/run.sh   the scenarios whose names contain these
# Exit 77 (skipped) when Debian's Chromium lacks the domain. Needs what tests/e2e/run.sh needs
# (chromium, the .venv, web/node_modules); it builds the device simulator and the web app the same way.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../../.." && pwd)"
cd "$ROOT"
[ -x /usr/bin/chromium ] || { echo "bt-emulated: /usr/bin/chromium missing (apt-get install chromium)" >&2; echo "0 passed, 1 failed"; exit 1; }
[ -x .venv/bin/moladis ] || { echo "bt-emulated: .venv missing: run make setup" >&2; echo "0 passed, 1 failed"; exit 1; }
[ -d web/node_modules ] || (cd web && npm ci --no-audit --no-fund)
[ -f build/firmware/CMakeCache.txt ] || cmake -S firmware -B build/firmware -DCMAKE_BUILD_TYPE=Debug >/dev/null
cmake --build build/firmware -j2 --target moladis-devsim >/dev/null
bash tests/e2e/device-values/build.sh
(cd web && npx vite build --logLevel error)
ln -sfn ../../web/node_modules tests/e2e/node_modules
web/node_modules/.bin/tsc -p tests/e2e/tsconfig.json || { echo "bt-emulated: the tests do not type-check"; echo "0 passed, 1 failed"; exit 1; }
exec web/node_modules/.bin/tsx tests/e2e/emulation/runner.ts

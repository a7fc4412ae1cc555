#!/usr/bin/env bash
# Browser tests: builds what they need (device simulator, web app), then runs tests/e2e/runner.ts.
#   tests/e2e/run.sh                         SQLite, PostgreSQL, then the HTTPS journeys
#   E2E_DATABASES=sqlite tests/e2e/run.sh    one database (default sqlite,postgresql,tls)
#   E2E_DATABASES=tls tests/e2e/run.sh       the HTTPS journeys only (caddy, moladis serve --tls)
#   E2E_ONLY=disconnect,orbit tests/e2e/run.sh   tests whose names contain one of these
# Needs: Debian's chromium, postgresql, caddy and libnss3-tools (installed here with apt when
# missing and run as root),
# the repo's .venv (make setup) and web/node_modules (npm ci in web/).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$ROOT"

need_apt=()
[ -x /usr/bin/chromium ] || need_apt+=(chromium)
compgen -G "/usr/lib/postgresql/*/bin/initdb" >/dev/null || need_apt+=(postgresql)
command -v caddy >/dev/null || need_apt+=(caddy)
command -v certutil >/dev/null || need_apt+=(libnss3-tools)
if [ ${#need_apt[@]} -gt 0 ]; then
  if [ "$(id -u)" = 0 ]; then
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need_apt[@]}" >/dev/null
  else
    echo "e2e: missing Debian packages: ${need_apt[*]} (apt-get install ${need_apt[*]})" >&2
    echo "0 passed, 1 failed"
    exit 1
  fi
fi
[ -x .venv/bin/moladis ] || { echo "e2e: .venv missing: run make setup" >&2; echo "0 passed, 1 failed"; exit 1; }
[ -d web/node_modules ] || (cd web && npm ci --no-audit --no-fund)

# The device simulator, rebuilt if the firmware changed (incremental: quick when up to date).
[ -f build/firmware/CMakeCache.txt ] || cmake -S firmware -B build/firmware -DCMAKE_BUILD_TYPE=Debug >/dev/null
cmake --build build/firmware -j2 --target moladis-devsim >/dev/null
bash tests/e2e/device-values/build.sh
(cd web && npx vite build --logLevel error)

# Node resolves playwright-core for tests/e2e from here (node_modules/ is gitignored).
ln -sfn ../../web/node_modules tests/e2e/node_modules
web/node_modules/.bin/tsc -p tests/e2e/tsconfig.json || { echo "e2e: the tests do not type-check"; echo "0 passed, 1 failed"; exit 1; }
exec web/node_modules/.bin/tsx tests/e2e/runner.ts

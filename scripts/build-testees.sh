#!/usr/bin/env bash
# Builds what the conformance testees run (the C++ testee comes from the firmware build).
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p build
if [ -f web/src/frame-spec/testee.ts ]; then
  web/node_modules/.bin/esbuild web/src/frame-spec/testee.ts --bundle --platform=node \
    --format=esm --log-level=warning --outfile=build/testee-ts.mjs
fi

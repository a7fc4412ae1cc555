#!/usr/bin/env bash
# Builds what the conformance testees run: build/testee-ts.mjs and build/firmware/testee-cpp.
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p build
if [ ! -f build/testee-ts.mjs ] || [ -n "$(find web/src/frame-spec -newer build/testee-ts.mjs -print -quit)" ]; then
  web/node_modules/.bin/esbuild web/src/frame-spec/testee.ts --bundle --platform=node \
    --format=esm --target=node20 --log-level=warning --outfile=build/testee-ts.mjs
fi
if command -v cmake >/dev/null && command -v g++ >/dev/null; then
  # Not fatal here: `make run` does not need it, and `make test` builds all of firmware/ anyway.
  { [ -f build/firmware/CMakeCache.txt ] || cmake -S firmware -B build/firmware -DCMAKE_BUILD_TYPE=Debug >/dev/null; } &&
    cmake --build build/firmware --target testee-cpp -j2 >/dev/null ||
    echo "warning: tests/conformance/testee-cpp could not be built (see: make firmware)" >&2
else
  echo "cmake or g++ missing: tests/conformance/testee-cpp is not built (make test installs them)" >&2
fi

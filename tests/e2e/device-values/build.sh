#!/usr/bin/env bash
# Builds build/e2e/device-values (tests/e2e/device-values/device_values.cpp) against the firmware's
# frame_spec codec, which `cmake --build build/firmware --target testee-cpp` builds (and testee-cpp
# beside it, which the tests use to read devsim's status back). Incremental: quick when up to date.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../../.." && pwd)"
cd "$ROOT"
[ -f build/firmware/CMakeCache.txt ] || cmake -S firmware -B build/firmware -DCMAKE_BUILD_TYPE=Debug >/dev/null
cmake --build build/firmware -j2 --target testee-cpp >/dev/null
lib=$(find build/firmware -name libmoladis_frame_spec_host.a -print -quit)
[ -n "$lib" ] || { echo "device-values: libmoladis_frame_spec_host.a not built under build/firmware" >&2; exit 1; }
libdir=$(dirname "$lib")
out=build/e2e/device-values
src=tests/e2e/device-values/device_values.cpp
if [ -x "$out" ] && [ "$out" -nt "$src" ] && [ "$out" -nt "$lib" ] && [ "$out" -nt "$libdir/libmoladis_frame_spec.a" ]; then exit 0; fi
mkdir -p build/e2e
g++ -std=c++17 -O1 -Wall -Wextra -Werror -I firmware/lib/frame_spec/src -I firmware/lib/frame_spec/host/include \
  "$src" "$libdir/libmoladis_frame_spec_host.a" "$libdir/libmoladis_frame_spec.a" -o "$out"

#!/usr/bin/env bash
# Compile check of the sketch (firmware/moladis) and both libraries (lib/core, lib/frame_spec)
# against the real Arduino SDK, as the Arduino IDE / arduino-cli would build them for
# arduino:mbed_nano:nano33ble: ArduinoCore-mbed's own defines.txt, cxxflags.txt (gnu++14) and
# includes.txt, no board macro of ours, for ArduinoBLE 1.3.7 and 2.0.1. Compiles to objects
# (the SDK has no libmbed.a, so nothing is linked). Fails on any error, and on any warning of
# -Wall -Wextra -Wdouble-promotion located in our files (the SDK's own warnings are counted,
# not fatal).
#   bash firmware/arduino/sdk_check.sh
# SDK: $MOLADIS_ARDUINO_SDK (an error when set to a folder without it), else ../shared/arduino-sdk beside the repo. Neither -> exit 77
# (skipped; scripts/run-all-tests.sh counts it as skipped, not passed). Outputs under
# build/arduino-sdk-check/ (the SDK folder may be read-only).
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
fw="$(dirname "$here")"
root="$(dirname "$fw")"
sdk="${MOLADIS_ARDUINO_SDK:-}"
if [ -n "$sdk" ] && [ ! -d "$sdk/ArduinoCore-mbed" ]; then
  echo "MOLADIS_ARDUINO_SDK=$sdk: expected a folder holding ArduinoCore-mbed/ and libraries/, found none" >&2
  exit 1
fi
if [ -z "$sdk" ] && [ -d "$root/../shared/arduino-sdk" ]; then sdk="$root/../shared/arduino-sdk"; fi
if [ -z "$sdk" ] || [ ! -d "$sdk/ArduinoCore-mbed" ]; then
  echo "SKIPPED: no Arduino SDK (set MOLADIS_ARDUINO_SDK, or put it at ../shared/arduino-sdk):" \
    "the sketch was not compiled against the real ArduinoCore-mbed/ArduinoBLE"
  exit 77
fi
sdk="$(cd "$sdk" && pwd)"
cxx=arm-none-eabi-g++
command -v "$cxx" >/dev/null || { echo "$cxx not found (make system-packages installs it)" >&2; exit 1; }
out="$root/build/arduino-sdk-check"
rm -rf "$out" && mkdir -p "$out"
C="$sdk/ArduinoCore-mbed"; V="$C/variants/ARDUINO_NANO33BLE"
base=(-nostdlib @"$V/defines.txt" @"$V/cxxflags.txt"
  -DARDUINO=10819 -DARDUINO_ARDUINO_NANO33BLE -DARDUINO_ARCH_MBED -DARDUINO_ARCH_NRF52840
  # Our warnings on top of the core's (cxxflags.txt turns two of them off).
  -Wall -Wextra -Wdouble-promotion -Wunused-parameter -Wmissing-field-initializers
  -I"$C/cores/arduino" -I"$C/cores/arduino/api/deprecated" -I"$C/cores/arduino/api/deprecated-avr-comp"
  -I"$V" -I"$C/libraries/Wire" -I"$C/libraries/SPI"
  -I"$sdk/libraries/Arduino_BMI270_BMM150-1.2.3/src" -I"$sdk/libraries/SSD1306Ascii-1.3.5/src"
  -I"$fw/lib/core/src" -I"$fw/lib/frame_spec/src")
tail_flags=(-iprefix"$C/cores/arduino/" @"$V/includes.txt")

# The .ino as arduino-cli turns it into C++: Arduino.h first, then the sketch (our .ino
# declares nothing the IDE would have to prototype).
{ echo '#include <Arduino.h>'; echo "#line 1 \"$fw/moladis/moladis.ino\""; cat "$fw/moladis/moladis.ino"; } \
  > "$out/moladis.ino.cpp"

# One job per line: "<ArduinoBLE version or -> <source>". The libraries include no ArduinoBLE
# header, so they are compiled once; every sketch file is compiled with each ArduinoBLE.
jobs="$out/jobs.txt"; : > "$jobs"
for src in "$fw"/lib/core/src/*.cpp "$fw"/lib/frame_spec/src/*.cpp; do echo "- $src" >> "$jobs"; done
for ble in 1.3.7 2.0.1; do
  for src in "$out/moladis.ino.cpp" "$fw"/moladis/*.cpp; do echo "$ble $src" >> "$jobs"; done
done

compile_one() {
  local ble="$1" src="$2" tag dir
  tag="libs"; [ "$ble" != "-" ] && tag="ArduinoBLE-$ble"
  dir="$out/$tag"; mkdir -p "$dir"
  local obj="$dir/$(basename "${src%.cpp}").o"
  local ble_inc=(-I"$sdk/libraries/ArduinoBLE-2.0.1/src")
  [ "$ble" != "-" ] && ble_inc=(-I"$sdk/libraries/ArduinoBLE-$ble/src")
  local sketch_inc=(); [ "$ble" != "-" ] && sketch_inc=(-I"$fw/moladis")
  if "$cxx" "${base[@]}" "${ble_inc[@]}" "${sketch_inc[@]}" "${tail_flags[@]}" "$src" -o "$obj" \
      > "$obj.log" 2>&1; then echo "ok $tag $src"; else echo "ERROR $tag $src"; fi
}
export -f compile_one
export out sdk fw cxx
# Arrays do not cross export: pass them through a file of NUL-separated words.
printf '%s\0' "${base[@]}" > "$out/base.args"; printf '%s\0' "${tail_flags[@]}" > "$out/tail.args"
compile_job() {
  local ble="${1%% *}" src="${1#* }"
  mapfile -d '' base < "$out/base.args"; mapfile -d '' tail_flags < "$out/tail.args"
  compile_one "$ble" "$src"
}
export -f compile_job
start=$SECONDS
tr '\n' '\0' < "$jobs" | xargs -0 -P "${MOLADIS_JOBS:-2}" -I{} bash -c 'compile_job "$1"' _ {} > "$out/results.txt"

status=0
printf '%-18s %6s %7s %14s %13s\n' "build" "files" "errors" "our warnings" "SDK warnings"
for tag in libs ArduinoBLE-1.3.7 ArduinoBLE-2.0.1; do
  files=$(grep -c " $tag " "$out/results.txt" || true)
  errors=$(grep -c "^ERROR $tag " "$out/results.txt" || true)
  ours=$(cat "$out/$tag"/*.log 2>/dev/null | grep -E "^($fw|$out)/[^:]*:[0-9]+:[0-9]+: (warning|error)" | sort -u | wc -l)
  theirs=$(cat "$out/$tag"/*.log 2>/dev/null | grep -E "^$sdk/[^:]*:[0-9]+:[0-9]+: warning" | sort -u | wc -l)
  printf '%-18s %6s %7s %14s %13s\n' "$tag" "$files" "$errors" "$ours" "$theirs"
  if [ "$errors" -ne 0 ] || [ "$ours" -ne 0 ]; then status=1; fi
done
expected=$(wc -l < "$jobs")
got=$(wc -l < "$out/results.txt")
[ "$got" -eq "$expected" ] || { echo "only $got of $expected compiles reported" >&2; status=1; }
echo "compiler: $($cxx --version | head -1); SDK: $sdk; $((SECONDS - start)) s"
if [ "$status" -ne 0 ]; then
  echo "== diagnostics in our files:"
  cat "$out"/*/*.log | grep -E -A3 "^($fw|$out)/[^:]*:[0-9]+:[0-9]+: (warning|error)" | head -80
  grep "^ERROR" "$out/results.txt"
fi
exit "$status"

#!/usr/bin/env bash
# Cross-compiles the frame spec library for the nRF52840 (Cortex-M4F) with Debian's
# gcc-arm-none-eabi, with the warnings of the device build as errors, and prints its flash
# and RAM use. Also links a small device-style program (encoder, commands, status) against
# newlib-nano to prove nothing pulls in malloc or exceptions.
#   firmware/lib/frame_spec/cross_build.sh [build-dir]   (default: build/frame_spec_arm)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
out="${1:-$root/build/frame_spec_arm}"
mkdir -p "$out"
cxx=arm-none-eabi-g++
if ! command -v "$cxx" >/dev/null; then
  echo "cross_build.sh: $cxx not found (apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi)" >&2
  exit 127
fi
flags=(-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -std=gnu++14 -fno-exceptions -fno-rtti
  -Wall -Wextra -Wdouble-promotion -Werror -Os -ffunction-sections -fdata-sections -I"$here/src")
objs=()
for src in "$here"/src/*.cpp; do
  obj="$out/$(basename "$src" .cpp).o"
  "$cxx" "${flags[@]}" -c "$src" -o "$obj"
  objs+=("$obj")
done
rm -f "$out/libmoladis_frame_spec.a"
arm-none-eabi-ar rcs "$out/libmoladis_frame_spec.a" "${objs[@]}"
echo "libmoladis_frame_spec.a (every object, before --gc-sections):"
arm-none-eabi-size -t "$out/libmoladis_frame_spec.a" | tail -1 | awk '{printf "  flash %d B (text %d + data %d), static RAM %d B (data %d + bss %d)\n", $1+$2, $1, $2, $2+$3, $2, $3}'

"$cxx" "${flags[@]}" "$here/tests/cross/link_check.cpp" "$out/libmoladis_frame_spec.a" \
  --specs=nano.specs --specs=nosys.specs -Wl,--gc-sections -Wl,-Map="$out/link_check.map" -o "$out/link_check.elf" 2>&1 |
  { grep -v "is not implemented and will always fail" || true; }
echo 'int main() { return 0; }' > "$out/empty.cpp"
"$cxx" "${flags[@]}" "$out/empty.cpp" --specs=nano.specs --specs=nosys.specs -Wl,--gc-sections -o "$out/empty.elf" 2>&1 |
  { grep -v "is not implemented and will always fail" || true; }
# Only the linked part of the map counts (the discarded-sections list comes before it).
if sed -n '/^Linker script and memory map/,$p' "$out/link_check.map" | grep -qE '_malloc_r|\bmalloc\b|__cxa_throw|_Unwind_'; then
  echo "cross_build.sh: the device program links malloc or __cxa_throw" >&2
  exit 1
fi
read -r t1 d1 b1 _ < <(arm-none-eabi-size "$out/link_check.elf" | tail -1)
read -r t0 d0 b0 _ < <(arm-none-eabi-size "$out/empty.elf" | tail -1)
echo "device program using SessionEncoder + commandDecode + statusEncode, minus an empty program:"
echo "  flash $((t1 + d1 - t0 - d0)) B, static RAM $((d1 + b1 - d0 - b0)) B (no malloc, no exceptions)"

#!/usr/bin/env bash
# Cross-build of the portable core (lib/core + lib/frame_spec) for the Cortex-M4F of the
# nRF52840 with Debian's arm-none-eabi-g++, linked into a bare-metal image (cross/nrf52840.ld,
# nosys specs), and its flash/RAM use. Fails on any warning (-Werror) and when the image does
# not fit 1 MB flash / 256 KB RAM.
#   bash firmware/cross/build.sh          build + size
#   bash firmware/cross/build.sh --run    also run it under qemu-system-arm (mps2-an386,
#                                         a Cortex-M4F): count instructions per phase, and fail
#                                         on a fault or a stack overflow (part of `make test`)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
fw="$(dirname "$here")"
out="${MOLADIS_CROSS_OUT:-$(dirname "$fw")/build/firmware-cross}"
mkdir -p "$out/obj"
out="$(cd "$out" && pwd)"
command -v arm-none-eabi-g++ >/dev/null || {
  echo "arm-none-eabi-g++ not found: apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi" >&2
  exit 1
}

CXXFLAGS=(-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard
  -std=gnu++14 -Os -g -Wall -Wextra -Wdouble-promotion -Werror
  -fno-exceptions -fno-rtti -fno-threadsafe-statics -ffunction-sections -fdata-sections
  -I"$fw/lib/core/src" -I"$fw/lib/frame_spec/src"
  -DMOLADIS_THROW_BIN="\"$here/throw_seed2_lsm9ds1_16g.bin\"")
sources=("$fw"/lib/core/src/*.cpp "$fw"/lib/frame_spec/src/*.cpp)
objects=()
for src in "${sources[@]}"; do
  obj="$out/obj/$(basename "$(dirname "$(dirname "$src")")")_$(basename "${src%.cpp}").o"
  arm-none-eabi-g++ "${CXXFLAGS[@]}" -c "$src" -o "$obj"
  objects+=("$obj")
done
# The pipeline again with its stage scopes compiled in (moladis/core/pipeline/profile.h), for
# baremetal_pipeline.cpp only: the firmware's objects above have none.
profiled=()
for src in "$fw"/lib/core/src/pipeline*.cpp; do
  obj="$out/obj/profiled_$(basename "${src%.cpp}").o"
  arm-none-eabi-g++ "${CXXFLAGS[@]}" -DMOLADIS_PIPELINE_PROFILE -c "$src" -o "$obj"
  profiled+=("$obj")
done
# The measuring harness (not firmware): start-up + QEMU counter, and one main per image.
for src in qemu_support baremetal_main baremetal_continuous baremetal_pipeline; do
  arm-none-eabi-g++ "${CXXFLAGS[@]}" -c "$here/$src.cpp" -o "$out/obj/$src.o"
done
# The device-only objects, without the measuring mains, for the core's own footprint.
arm-none-eabi-ar rcs "$out/libmoladis_core_arm.a" "${objects[@]}"
link() {  # image name, main object, objects linked ahead of the core's archive
  arm-none-eabi-g++ -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard \
    --specs=nosys.specs --specs=nano.specs -nostartfiles -Wl,--gc-sections \
    -T "$here/nrf52840.ld" -Wl,-Map="$out/$1.map" \
    "$out/obj/$2.o" "$out/obj/qemu_support.o" "${@:3}" "$out/libmoladis_core_arm.a" -lm -o "$out/$1.elf"
}
link moladis_core baremetal_main
# Continuous mode over a session file (bench/moladis_bench/bench_device_latency.py runs it).
link moladis_continuous baremetal_continuous
# The pipeline's stages counted on the windows moladis_continuous kept (windows.bin; the bench runs it).
link moladis_pipeline baremetal_pipeline "${profiled[@]}"

# No heap, no exceptions: the core and codec must not even reference an allocator.
heap=$(arm-none-eabi-nm -u "$out/libmoladis_core_arm.a" | awk '{print $2}' | sort -u |
  grep -E '^(malloc|calloc|realloc|free|_malloc_r|_free_r|_Zn[wa]|_Zd[la]|__cxa_throw|__cxa_allocate_exception)' || true)
if [ -n "$heap" ]; then
  echo "the core references heap or exception functions: $heap" >&2
  exit 1
fi
echo "== core + codec reference no allocator and no exception function (arm-none-eabi-nm -u)"

echo "== arm-none-eabi-size (Berkeley): text = flash code+rodata, data = initialised RAM, bss = zeroed RAM"
arm-none-eabi-size "$out/moladis_core.elf"
read -r text data bss _ < <(arm-none-eabi-size "$out/moladis_core.elf" | tail -1)
throw_bytes=$(stat -c %s "$here/throw_seed2_lsm9ds1_16g.bin")
flash=$((text + data))
stack=32768  # nrf52840.ld _stack_size: the mbed main thread stack the core runs on
ram=$((data + bss - stack))  # size(1) counts the NOLOAD .stack section in bss
echo "flash: $flash B of 1048576 ($((flash * 100 / 1048576)) %), of which $throw_bytes B is the test throw (not in the firmware)"
echo "RAM:   $ram B static + $stack B stack = $((ram + stack)) B of 262144 ($(((ram + stack) * 100 / 262144)) %)"
echo "== largest RAM symbols"
arm-none-eabi-nm -C --size-sort -S "$out/moladis_core.elf" | awk '$3 ~ /[bBdD]/' | tail -4

if [ "${1:-}" = "--run" ]; then
  command -v qemu-system-arm >/dev/null || {
    echo "qemu-system-arm not found: apt-get install qemu-system-arm" >&2
    exit 1
  }
  echo "== qemu-system-arm -M mps2-an386 -icount shift=0 (1 instruction per virtual ns)"
  # A clipped 6 s button capture through Device: capture, pipeline, transfer, ack. The image exits
  # 0 only when the capture was acked and the stack stayed inside nrf52840.ld's 32 KB; a fault
  # prints pc/lr/cfsr/bfar and exits 3 (qemu_support.cpp).
  timeout 600 qemu-system-arm -M mps2-an386 -nographic -monitor none -serial none \
    -semihosting-config enable=on,target=native -icount shift=0,align=off,sleep=off \
    -kernel "$out/moladis_core.elf" || {
    echo "the core's image under QEMU exited $?: expected 0 (acked, no fault, stack within its size)" >&2
    exit 1
  }
  echo
fi

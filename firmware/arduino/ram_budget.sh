#!/usr/bin/env bash
# RAM budget of the device image, from what can be measured without linking (the SDK has
# no libmbed.a): static RAM (.data + .bss) of the MOLADIS objects and of every library the
# sketch uses, compiled with the core's own flags, plus mbed's stacks and the heap BLE.begin()
# takes, read from the variant's mbed_config.h and from ArduinoBLE's source. Prints a
# markdown table (firmware/arduino/RAM.md holds its last output).
#   bash firmware/arduino/ram_budget.sh [1.3.7|2.0.1]     (default 2.0.1)
# SDK located as in sdk_check.sh; none -> exit 77.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
fw="$(dirname "$here")"; root="$(dirname "$fw")"
sdk="${MOLADIS_ARDUINO_SDK:-$root/../shared/arduino-sdk}"
[ -d "$sdk/ArduinoCore-mbed" ] || { echo "SKIPPED: no Arduino SDK at $sdk"; exit 77; }
sdk="$(cd "$sdk" && pwd)"
ble="${1:-2.0.1}"
C="$sdk/ArduinoCore-mbed"; V="$C/variants/ARDUINO_NANO33BLE"
out="$root/build/arduino-ram/$ble"; rm -rf "$out"; mkdir -p "$out"
common=(-nostdlib @"$V/defines.txt" -DARDUINO=10819 -DARDUINO_ARDUINO_NANO33BLE
  -DARDUINO_ARCH_MBED -DARDUINO_ARCH_NRF52840 -w
  -I"$C/cores/arduino" -I"$C/cores/arduino/api/deprecated" -I"$C/cores/arduino/api/deprecated-avr-comp"
  -I"$V" -I"$C/libraries/Wire" -I"$C/libraries/SPI" -I"$sdk/libraries/ArduinoBLE-$ble/src"
  -I"$sdk/libraries/Arduino_BMI270_BMM150-1.2.3/src" -I"$sdk/libraries/SSD1306Ascii-1.3.5/src"
  -I"$fw/lib/core/src" -I"$fw/lib/frame_spec/src" -I"$fw/moladis")
tail_flags=(-iprefix"$C/cores/arduino/" @"$V/includes.txt")

{ echo '#include <Arduino.h>'; cat "$fw/moladis/moladis.ino"; } > "$out/moladis.ino.cpp"
group_files() {
  case "$1" in
    moladis) echo "$out/moladis.ino.cpp" "$fw"/moladis/*.cpp "$fw"/lib/core/src/*.cpp "$fw"/lib/frame_spec/src/*.cpp ;;
    # HCICordioTransport.cpp needs Cordio driver headers the trimmed SDK has not got; its
    # statics are counted from its source in their own row below.
    ArduinoBLE) find "$sdk/libraries/ArduinoBLE-$ble/src" \( -name '*.cpp' -o -name '*.c' \) \
                  ! -name HCICordioTransport.cpp | sort ;;
    Arduino_BMI270_BMM150) find "$sdk/libraries/Arduino_BMI270_BMM150-1.2.3/src" -name '*.cpp' -o -name '*.c' | sort ;;
    SSD1306Ascii) find "$sdk/libraries/SSD1306Ascii-1.3.5/src" -name '*.cpp' | sort ;;
    Wire) echo "$C/libraries/Wire/Wire.cpp" ;;
  esac
}
static_bytes() {  # .data + .bss of the objects of one group
  local group="$1" n=0 src obj
  mkdir -p "$out/$group"
  for src in $(group_files "$group"); do
    obj="$out/$group/$(echo "$src" | md5sum | cut -c1-8)_$(basename "$src").o"
    if [[ "$src" == *.c ]]; then
      arm-none-eabi-gcc "${common[@]}" @"$V/cflags.txt" "${tail_flags[@]}" "$src" -o "$obj" ||
        { echo "does not compile: $src" >&2; exit 1; }
    else
      arm-none-eabi-g++ "${common[@]}" @"$V/cxxflags.txt" "${tail_flags[@]}" "$src" -o "$obj" ||
        { echo "does not compile: $src" >&2; exit 1; }
    fi
  done
  arm-none-eabi-size -t "$out/$group"/*.o | tail -1 | awk '{print $2 + $3}'
}
cfg() { awk -v k="$1" '$1 == "#define" && $2 == k {print $3}' "$V/mbed_config.h"; }
ram=$(awk '/RAM \(rwx\)/ {print}' "$V/linker_script.ld")
main_stack=$(cfg MBED_CONF_RTOS_MAIN_THREAD_STACK_SIZE)
boot_stack=$(($(cfg MBED_CONF_TARGET_BOOT_STACK_SIZE)))
idle_stack=$(( $(cfg MBED_CONF_RTOS_IDLE_THREAD_STACK_SIZE) + $(cfg MBED_CONF_RTOS_IDLE_THREAD_STACK_SIZE_TICKLESS_EXTRA) ))
timer_stack=$(cfg MBED_CONF_RTOS_TIMER_THREAD_STACK_SIZE)
thread_stack=$(cfg MBED_CONF_RTOS_THREAD_STACK_SIZE)
hci_buffer=$(cfg MBED_CONF_CORDIO_NORDIC_LL_HCI_DRIVER_BUFFER_SIZE)
# 0x40000 minus RAM_NVIC (0x100) and RAM_CRASH_DATA (0x100), as the linker script lays it out.
total=$((0x40000 - 0x100 - 0x100))

ours=$(static_bytes moladis); bleb=$(static_bytes ArduinoBLE); bosch=$(static_bytes Arduino_BMI270_BMM150)
ssd=$(static_bytes SSD1306Ascii); wire=$(static_bytes Wire)
cordio_transport=300  # HCICordioTransportClass: RingBufferN<256> _rxBuf + flags; EventFlags; Thread*
sum=$((ours + bleb + bosch + ssd + wire + cordio_transport + main_stack + boot_stack + idle_stack + timer_stack + thread_stack + hci_buffer))
printf '| what | bytes | source |\n|---|---:|---|\n'
printf '| RAM of the nRF52840 for the application | %d | linker_script.ld: `%s` minus NVIC and crash-data areas |\n' "$total" "$(echo "$ram" | sed 's/^ *//')"
printf '| MOLADIS sketch + lib/core + lib/frame_spec, .data + .bss | %d | `arm-none-eabi-size` of the objects (the .ino and %d .cpp), core flags |\n' "$ours" "$(( $(group_files moladis | wc -w) - 1 ))"
printf '| ArduinoBLE %s, .data + .bss | %d | same, every source of the library (upper bound: before `--gc-sections`) |\n' "$ble" "$bleb"
printf '| ArduinoBLE HCICordioTransport.cpp statics | %d | from its source (RingBufferN<256>, EventFlags, a pointer), rounded up: it needs Cordio headers the SDK copy lacks |\n' "$cordio_transport"
printf '| Arduino_BMI270_BMM150 1.2.3 (+ Bosch APIs) | %d | same |\n' "$bosch"
printf '| SSD1306Ascii 1.3.5 | %d | same |\n' "$ssd"
printf '| Wire (core library) | %d | same |\n' "$wire"
printf '| mbed main thread stack (static in RTX) | %d | mbed_config.h `MBED_CONF_RTOS_MAIN_THREAD_STACK_SIZE` |\n' "$main_stack"
printf '| ISR / boot stack | %d | `MBED_CONF_TARGET_BOOT_STACK_SIZE` |\n' "$boot_stack"
printf '| RTX idle + timer threads | %d | `..._IDLE_THREAD_STACK_SIZE` (+ tickless extra), `..._TIMER_THREAD_STACK_SIZE` |\n' "$((idle_stack + timer_stack))"
printf '| Cordio HCI driver buffer (heap, at `BLE.begin()`) | %d | `MBED_CONF_CORDIO_NORDIC_LL_HCI_DRIVER_BUFFER_SIZE` |\n' "$hci_buffer"
printf '| ArduinoBLE `bleLoop` thread stack (heap, `new rtos::Thread()`) | %d | HCICordioTransport.cpp, default `MBED_CONF_RTOS_THREAD_STACK_SIZE` |\n' "$thread_stack"
printf '| **sum of the above** | **%d** | |\n' "$sum"
printf '| **left for mbed OS / Arduino core statics and the rest of the heap** | **%d** | not measurable without libmbed.a: the boot report (`free heap after BLE.begin()`) is the real figure |\n' "$((total - sum))"

// The device's BLE identity in SPEC terms: the address as ArduinoBLE prints it
// ("aa:bb:cc:dd:ee:ff", most significant byte first) to the session header's device_id
// (transmitted order, least significant byte first), and the advertised name of SPEC 2.
#pragma once

#include <stddef.h>
#include <stdint.h>

namespace moladis {
namespace core {

// False (and `device_id` untouched) unless `text` is six hex pairs separated by ':'.
bool deviceIdFromAddress(const char* text, uint8_t device_id[6]);

// "MOLADIS-" + the last two bytes of device_id in lowercase hex, as the server names devices
// (device_id hex, last four digits). `out` needs 13 bytes; returns false when it is smaller.
bool advertisedName(const uint8_t device_id[6], char* out, size_t capacity);

}  // namespace core
}  // namespace moladis

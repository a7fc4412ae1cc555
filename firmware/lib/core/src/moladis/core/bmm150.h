// BMM150 (the Nano 33 BLE Rev2's magnetometer): its eight data registers -> the field in µT by
// Bosch's floating-point compensation -> SPEC counts of 0.3125 µT in the BMI270's axes.
//
// Why not the Arduino_BMI270_BMM150 library's readMagneticField(): the library builds Bosch's
// bmm150.c without BMM150_USE_FLOATING_POINT, so its fixed-point path ends in `/ 16` and hands
// over whole µT, 3.2 SPEC counts per step. The formulas below are Bosch's float ones (bmm150.c
// 2.0.0 as bundled with the library 1.2.3: compensate_x/y/z), same operations in the same order,
// so on the host they give Bosch's float results bit for bit (tests/bmm150_test.cpp; on the
// Cortex-M4F the compiler may fuse a multiply-add, a difference in the last float bit).
//
// Pure functions, no Arduino or Bosch headers: the sketch reads the registers and the trim.
#pragma once

#include <stddef.h>
#include <stdint.h>

namespace moladis {
namespace core {

// Factory trim of one BMM150 (Bosch's struct bmm150_trim_registers, same names and types), read
// once at init from 0x5D..0x71 (the library's bmm150_init() leaves it in bmm150_dev::trim_data).
struct Bmm150Trim {
  int8_t dig_x1;
  int8_t dig_y1;
  int8_t dig_x2;
  int8_t dig_y2;
  uint16_t dig_z1;
  int16_t dig_z2;
  int16_t dig_z3;
  int16_t dig_z4;
  uint8_t dig_xy1;
  int8_t dig_xy2;
  uint16_t dig_xyz1;
};

// Raw ADC values of one measurement: x, y 13-bit and z 15-bit signed, the hall resistance 14-bit.
struct Bmm150Raw {
  int16_t x;
  int16_t y;
  int16_t z;
  uint16_t rhall;
};

// The data registers DATAX_LSB (0x42) .. RHALL_MSB (0x49), read as one burst (the chip keeps a
// burst's axes from one measurement).
constexpr uint8_t kBmm150DataRegister = 0x42;
constexpr size_t kBmm150DataBytes = 8;

// Raw values as the datasheet packs them (and bmm150_read_mag_data() unpacks them).
Bmm150Raw bmm150Unpack(const uint8_t regs[kBmm150DataBytes]);

// Bosch's float compensation, µT in the BMM150's own axes. False (out_uT untouched) when an
// axis reports ADC overflow (x, y -4096; z -16384), the hall resistance is 0 or the trim cannot
// compensate (dig_xyz1, dig_z1 or dig_z2 zero): Bosch's code writes 0.0 µT for those, which
// would be a wrong reading rather than none.
bool bmm150CompensateMicrotesla(const Bmm150Raw& raw, const Bmm150Trim& trim, float out_uT[3]);

// µT -> SPEC counts at `mag_scale_pT` pico-tesla per count (312500 for the BMM150), rounded to
// nearest, saturated to int16.
int16_t bmm150MicroteslaToCounts(float uT, uint32_t mag_scale_pT);

// BMM150 chip axes -> the BMI270's chip axes (those of the accelerometer/gyroscope counts the
// device sends; SPEC 4.2 wants all nine in them): x stays, y and z are negated, a 180° turn
// about x. Derived, not measured (firmware/README.md, "BMM150 in the accelerometer's frame").
// -32768 is sent as +32767 rather than wrapping.
void bmm150AxesToBmi270(const int16_t bmm150_axes[3], int16_t bmi270_axes[3]);

// The whole chain for one burst of data registers: counts in the BMI270's axes. False when the
// measurement cannot be compensated (see above); the caller keeps its previous reading.
bool bmm150RegistersToCounts(const uint8_t regs[kBmm150DataBytes], const Bmm150Trim& trim,
                             uint32_t mag_scale_pT, int16_t counts[3]);

}  // namespace core
}  // namespace moladis

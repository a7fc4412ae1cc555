#include "moladis/core/bmm150.h"

#include <math.h>

namespace moladis {
namespace core {
namespace {

// ADC overflow markers (bmm150_defs.h BMM150_OVERFLOW_ADCVAL_XYAXES_FLIP / _ZAXIS_HALL).
constexpr int16_t kOverflowXy = -4096;
constexpr int16_t kOverflowZ = -16384;

// The factor both x and y share: the hall resistance's correction of the sensitivity
// (compensate_x/compensate_y of bmm150.c, float branch, before the axis's own trim).
float xySensitivity(uint16_t rhall, const Bmm150Trim& t) {
  const float r = ((float)t.dig_xyz1) * 16384.0f / rhall - 16384.0f;
  const float quadratic = ((float)t.dig_xy2) * (r * r / 268435456.0f);
  return quadratic + r * ((float)t.dig_xy1) / 16384.0f + 256.0f;
}

float compensateXy(int16_t raw, float sensitivity, int8_t dig_2, int8_t dig_1) {
  const float axis = ((float)dig_2) + 160.0f;
  const float scaled = raw * (sensitivity * axis);
  return ((scaled / 8192.0f) + (((float)dig_1) * 8.0f)) / 16.0f;
}

float compensateZ(int16_t raw, uint16_t rhall, const Bmm150Trim& t) {
  const float z0 = ((float)raw) - ((float)t.dig_z4);
  const float z1 = ((float)rhall) - ((float)t.dig_xyz1);
  const float z2 = ((float)t.dig_z3) * z1;
  const float z3 = ((float)t.dig_z1) * ((float)rhall) / 32768.0f;
  const float z4 = ((float)t.dig_z2) + z3;
  const float z5 = (z0 * 131072.0f) - z2;
  return (z5 / (z4 * 4.0f)) / 16.0f;
}

int16_t negateSaturating(int16_t v) { return v == INT16_MIN ? INT16_MAX : static_cast<int16_t>(-v); }

}  // namespace

Bmm150Raw bmm150Unpack(const uint8_t regs[kBmm150DataBytes]) {
  // x, y: LSB bits 7..3 are the 5 low bits, MSB the signed high 8; z: LSB bits 7..1, 7 low
  // bits; rhall: LSB bits 7..2, 6 low bits, unsigned. Multiplying the signed MSB keeps the
  // sign without shifting a negative value.
  Bmm150Raw raw;
  raw.x = static_cast<int16_t>(static_cast<int8_t>(regs[1]) * 32 + (regs[0] >> 3));
  raw.y = static_cast<int16_t>(static_cast<int8_t>(regs[3]) * 32 + (regs[2] >> 3));
  raw.z = static_cast<int16_t>(static_cast<int8_t>(regs[5]) * 128 + (regs[4] >> 1));
  raw.rhall = static_cast<uint16_t>((regs[7] << 6) | (regs[6] >> 2));
  return raw;
}

bool bmm150CompensateMicrotesla(const Bmm150Raw& raw, const Bmm150Trim& trim, float out_uT[3]) {
  if (raw.x == kOverflowXy || raw.y == kOverflowXy || raw.z == kOverflowZ) return false;
  if (raw.rhall == 0 || trim.dig_xyz1 == 0 || trim.dig_z1 == 0 || trim.dig_z2 == 0) return false;
  const float sensitivity = xySensitivity(raw.rhall, trim);
  out_uT[0] = compensateXy(raw.x, sensitivity, trim.dig_x2, trim.dig_x1);
  out_uT[1] = compensateXy(raw.y, sensitivity, trim.dig_y2, trim.dig_y1);
  out_uT[2] = compensateZ(raw.z, raw.rhall, trim);
  return true;
}

int16_t bmm150MicroteslaToCounts(float uT, uint32_t mag_scale_pT) {
  const float counts = uT * (1.0e6f / static_cast<float>(mag_scale_pT));
  if (counts != counts) return 0;  // NaN: cannot come from finite trim, but never UB
  if (counts >= 32767.0f) return INT16_MAX;
  if (counts <= -32768.0f) return INT16_MIN;
  return static_cast<int16_t>(lroundf(counts));
}

void bmm150AxesToBmi270(const int16_t bmm150_axes[3], int16_t bmi270_axes[3]) {
  bmi270_axes[0] = bmm150_axes[0];
  bmi270_axes[1] = negateSaturating(bmm150_axes[1]);
  bmi270_axes[2] = negateSaturating(bmm150_axes[2]);
}

bool bmm150RegistersToCounts(const uint8_t regs[kBmm150DataBytes], const Bmm150Trim& trim,
                             uint32_t mag_scale_pT, int16_t counts[3]) {
  float uT[3];
  if (!bmm150CompensateMicrotesla(bmm150Unpack(regs), trim, uT)) return false;
  int16_t chip[3];
  for (int a = 0; a < 3; ++a) chip[a] = bmm150MicroteslaToCounts(uT[a], mag_scale_pT);
  bmm150AxesToBmi270(chip, counts);
  return true;
}

}  // namespace core
}  // namespace moladis

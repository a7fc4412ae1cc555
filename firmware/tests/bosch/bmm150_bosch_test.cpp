// core/bmm150.h against Bosch's own bmm150.c (the copy in the SDK's Arduino_BMI270_BMM150
// 1.2.3, compiled here with BMM150_USE_FLOATING_POINT; built only where the SDK is found, see
// firmware/CMakeLists.txt). Bosch's bmm150_read_mag_data() reads the eight data registers
// through a fake bus and compensates them with the trim set in its device struct; ours must
// give the same floats, bit for bit, for thousands of seeded random registers and trims.
#include <gtest/gtest.h>

#include <string.h>

#include <random>

#include "bmm150.h"
#include "moladis/core/bmm150.h"

namespace moladis {
namespace {

uint8_t g_regs[8];  // what the fake bus answers for 0x42..0x49

BMM150_INTF_RET_TYPE fakeRead(uint8_t reg_addr, uint8_t* data, uint32_t len, void*) {
  if (reg_addr != 0x42 || len != 8) return -1;  // bmm150_read_mag_data reads exactly this
  memcpy(data, g_regs, 8);
  return 0;
}
BMM150_INTF_RET_TYPE fakeWrite(uint8_t, const uint8_t*, uint32_t, void*) { return -1; }
void fakeDelay(uint32_t, void*) {}

struct BoschDevice {
  bmm150_dev dev;
  explicit BoschDevice(const core::Bmm150Trim& t) {
    memset(&dev, 0, sizeof dev);
    dev.intf = BMM150_I2C_INTF;
    dev.read = fakeRead;
    dev.write = fakeWrite;
    dev.delay_us = fakeDelay;
    dev.intf_ptr = g_regs;  // Bosch refuses a null interface pointer; the fake ignores it
    dev.trim_data.dig_x1 = t.dig_x1;
    dev.trim_data.dig_y1 = t.dig_y1;
    dev.trim_data.dig_x2 = t.dig_x2;
    dev.trim_data.dig_y2 = t.dig_y2;
    dev.trim_data.dig_z1 = t.dig_z1;
    dev.trim_data.dig_z2 = t.dig_z2;
    dev.trim_data.dig_z3 = t.dig_z3;
    dev.trim_data.dig_z4 = t.dig_z4;
    dev.trim_data.dig_xy1 = t.dig_xy1;
    dev.trim_data.dig_xy2 = t.dig_xy2;
    dev.trim_data.dig_xyz1 = t.dig_xyz1;
  }
};

// Trims spread around what BMM150 parts carry, registers over the whole 8-byte space with the
// hall resistance kept in its working range (Bosch's float code divides by it unguarded
// against tiny values; so does ours).
core::Bmm150Trim randomTrim(std::mt19937& rng) {
  auto in = [&rng](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  core::Bmm150Trim t;
  t.dig_x1 = int8_t(in(-20, 20));
  t.dig_y1 = int8_t(in(-20, 20));
  t.dig_x2 = int8_t(in(-40, 40));
  t.dig_y2 = int8_t(in(-40, 40));
  t.dig_z1 = uint16_t(in(20000, 28000));
  t.dig_z2 = int16_t(in(400, 1000));
  t.dig_z3 = int16_t(in(-500, 500));
  t.dig_z4 = int16_t(in(-200, 200));
  t.dig_xy1 = uint8_t(in(0, 60));
  t.dig_xy2 = int8_t(in(-20, 20));
  t.dig_xyz1 = uint16_t(in(5000, 8000));
  return t;
}

TEST(Bmm150AgainstBoschSource, FloatCompensationIsBitIdentical) {
  std::mt19937 rng(20261216);
  int compared = 0, overflow = 0;
  for (int trial = 0; trial < 5000; ++trial) {
    const core::Bmm150Trim trim = randomTrim(rng);
    BoschDevice bosch(trim);
    for (int b = 0; b < 6; ++b) g_regs[b] = uint8_t(rng());
    const uint16_t rhall = uint16_t(std::uniform_int_distribution<int>(4000, 9000)(rng));
    g_regs[6] = uint8_t((rhall & 0x3F) << 2);
    g_regs[7] = uint8_t(rhall >> 6);
    if (trial % 50 == 0) g_regs[1] = 0x80, g_regs[0] = 0x00;  // x = -4096: ADC overflow

    bmm150_mag_data theirs;
    ASSERT_EQ(bmm150_read_mag_data(&theirs, &bosch.dev), BMM150_OK);
    const core::Bmm150Raw raw = core::bmm150Unpack(g_regs);
    float ours[3] = {0, 0, 0};
    if (!core::bmm150CompensateMicrotesla(raw, trim, ours)) {
      // Bosch writes 0.0 µT on the overflowing axis; ours reports no reading at all.
      ASSERT_TRUE(raw.x == -4096 || raw.y == -4096 || raw.z == -16384) << "trial " << trial;
      ASSERT_TRUE(theirs.x == 0.0f || theirs.y == 0.0f || theirs.z == 0.0f) << "trial " << trial;
      ++overflow;
      continue;
    }
    ASSERT_EQ(ours[0], theirs.x) << "trial " << trial;
    ASSERT_EQ(ours[1], theirs.y) << "trial " << trial;
    ASSERT_EQ(ours[2], theirs.z) << "trial " << trial;
    ++compared;
  }
  EXPECT_GE(overflow, 100);
  EXPECT_GE(compared, 4800);
}

TEST(Bmm150AgainstBoschSource, UnpacksAsBoschDoes) {
  // Bosch's unpacking seen through its own compensation, with a trim that makes x and y
  // exact: dig_xyz1 = rhall (no hall term), x2 = y2 = 96 (axis factor 256), x1 = y1 = 0, so
  // Bosch's µT is raw / 2, whatever the random register bytes are.
  std::mt19937 rng(7);
  const core::Bmm150Trim trim = {0, 0, 96, 96, 24747, 763, 0, 0, 0, 0, 6615};
  BoschDevice bosch(trim);
  for (int trial = 0; trial < 2000; ++trial) {
    for (int b = 0; b < 8; ++b) g_regs[b] = uint8_t(rng());
    g_regs[6] = uint8_t((6615 & 0x3F) << 2) | (g_regs[6] & 0x03);  // the DRDY and spare bits stay random
    g_regs[7] = uint8_t(6615 >> 6);
    bmm150_mag_data theirs;
    ASSERT_EQ(bmm150_read_mag_data(&theirs, &bosch.dev), BMM150_OK);
    const core::Bmm150Raw raw = core::bmm150Unpack(g_regs);
    EXPECT_EQ(raw.rhall, 6615);
    if (raw.x != -4096) {
      EXPECT_EQ(theirs.x, raw.x * 0.5f) << trial;
    }
    if (raw.y != -4096) {
      EXPECT_EQ(theirs.y, raw.y * 0.5f) << trial;
    }
  }
}

}  // namespace
}  // namespace moladis

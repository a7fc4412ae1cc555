// BMM150: register unpacking, Bosch's compensation, SPEC counts and the axis map into the
// BMI270's frame (moladis/core/bmm150.h). The reference formulas here are an independent
// transcription of bmm150.c 2.0.0 (the copy bundled with Arduino_BMI270_BMM150 1.2.3) in
// double precision and, for the library's old whole-µT path, its fixed-point integer code.
// tests/bosch/bmm150_bosch_test.cpp checks the same functions against Bosch's own compiled
// source where the SDK is present.
#include <gtest/gtest.h>

#include <math.h>

#include <set>

#include "moladis/core/bmm150.h"
#include "moladis/core/sensor.h"

namespace moladis {
namespace {

using core::Bmm150Raw;
using core::Bmm150Trim;

// Trim sets of the kind BMM150 parts carry (x2/y2 ~ 26, z1 ~ 24700, z2 ~ 760, xyz1 ~ 6600),
// and one with every term non-zero and of both signs, so no term of the formulas goes untested.
// Plausible values, not a particular chip's.
constexpr Bmm150Trim kTypicalTrim = {0, 0, 26, 26, 24747, 763, 0, 0, 29, -3, 6615};
constexpr Bmm150Trim kEveryTermTrim = {-5, 7, -12, 31, 23100, 612, -230, 85, 41, -6, 7012};

// Bosch's float compensation (bmm150.c, BMM150_USE_FLOATING_POINT), re-typed in double.
double referenceXy(int16_t raw, uint16_t rhall, int8_t dig_1, int8_t dig_2, const Bmm150Trim& t) {
  const double r = t.dig_xyz1 * 16384.0 / rhall - 16384.0;
  const double s = t.dig_xy2 * (r * r / 268435456.0) + r * t.dig_xy1 / 16384.0;
  return (raw * ((s + 256.0) * (dig_2 + 160.0)) / 8192.0 + dig_1 * 8.0) / 16.0;
}

double referenceZ(int16_t raw, uint16_t rhall, const Bmm150Trim& t) {
  const double num = (raw - t.dig_z4) * 131072.0 - t.dig_z3 * (double(rhall) - t.dig_xyz1);
  return num / ((t.dig_z2 + t.dig_z1 * double(rhall) / 32768.0) * 4.0) / 16.0;
}

// Bosch's fixed-point compensate_x (the library's build): whole µT.
int16_t libraryFixedPointX(int16_t raw, uint16_t rhall, const Bmm150Trim& t) {
  const int32_t x1 = int32_t(t.dig_xyz1) * 16384;
  const int16_t r = int16_t(uint16_t(uint16_t(x1 / rhall) - uint16_t(0x4000)));
  const int32_t x4 = int32_t(t.dig_xy2) * ((int32_t(r) * r) / 128);
  const int32_t x6 = int32_t(r) * int32_t(int16_t(t.dig_xy1) * 128);
  const int32_t x7 = (x4 + x6) / 512 + int32_t(0x100000);
  const int32_t x9 = (x7 * int32_t(int16_t(t.dig_x2) + 0xA0)) / 4096;
  const int16_t v = int16_t((int32_t(raw) * x9) / 8192);
  return int16_t((v + int16_t(t.dig_x1) * 8) / 16);
}

// Registers 0x42..0x49 for given raw values, packed as the datasheet lays them out.
void pack(int16_t x, int16_t y, int16_t z, uint16_t rhall, uint8_t regs[8]) {
  regs[0] = uint8_t((x & 0x1F) << 3);
  regs[1] = uint8_t((x >> 5) & 0xFF);
  regs[2] = uint8_t((y & 0x1F) << 3);
  regs[3] = uint8_t((y >> 5) & 0xFF);
  regs[4] = uint8_t((z & 0x7F) << 1);
  regs[5] = uint8_t((z >> 7) & 0xFF);
  regs[6] = uint8_t(((rhall & 0x3F) << 2) | 0x01);  // bit 0: data ready, not part of rhall
  regs[7] = uint8_t(rhall >> 6);
}

TEST(Bmm150, UnpacksTheDatasheetLayout) {
  // x = 0x0ABC (2748): LSB 0b11100xxx, MSB 0x55; y = -1: all ones; z = -16000; rhall 6615.
  const uint8_t regs[8] = {0xE0 | 0x07, 0x55, 0xF8 | 0x02, 0xFF, 0x00 | 0x01, 0x83, 0x5C | 0x01, 0x67};
  const Bmm150Raw raw = core::bmm150Unpack(regs);
  EXPECT_EQ(raw.x, 0x55 * 32 + 0x1C);         // the 3 low bits of the LSB are not data
  EXPECT_EQ(raw.y, -1);
  EXPECT_EQ(raw.z, int8_t(0x83) * 128 + 0);   // -125 * 128: sign from the MSB
  EXPECT_EQ(raw.rhall, (0x67 << 6) | (0x5C >> 2));
  // Round trip over the whole signed range of each field.
  for (int16_t x : {int16_t(-4096), int16_t(-1), int16_t(0), int16_t(1), int16_t(4095)}) {
    for (int16_t z : {int16_t(-16384), int16_t(-77), int16_t(16383)}) {
      uint8_t r[8];
      pack(x, int16_t(-x - 1), z, 16383, r);
      const Bmm150Raw u = core::bmm150Unpack(r);
      EXPECT_EQ(u.x, x);
      EXPECT_EQ(u.y, -x - 1);
      EXPECT_EQ(u.z, z);
      EXPECT_EQ(u.rhall, 16383);
    }
  }
}

TEST(Bmm150, CompensationMatchesBoschFloatFormula) {
  int checked = 0;
  for (const Bmm150Trim& t : {kTypicalTrim, kEveryTermTrim}) {
    for (uint16_t rhall : {uint16_t(5800), uint16_t(6615), uint16_t(7400)}) {
      for (int16_t raw : {int16_t(-4095), int16_t(-1234), int16_t(-1), int16_t(0), int16_t(7),
                          int16_t(345), int16_t(4095)}) {
        const int16_t raw_z = int16_t(raw * 4);  // z spans 15 bits
        float uT[3] = {0, 0, 0};
        ASSERT_TRUE(core::bmm150CompensateMicrotesla({raw, int16_t(-raw), raw_z, rhall}, t, uT));
        EXPECT_NEAR(uT[0], referenceXy(raw, rhall, t.dig_x1, t.dig_x2, t), 1e-3);
        EXPECT_NEAR(uT[1], referenceXy(int16_t(-raw), rhall, t.dig_y1, t.dig_y2, t), 1e-3);
        EXPECT_NEAR(uT[2], referenceZ(raw_z, rhall, t), 1e-3);
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 42);
  // A value worked by hand from the formula: typical trim, rhall = xyz1 (so the hall terms
  // vanish: r = 0), raw x = 1000 -> 1000 * 256 * 186 / 8192 / 16 = 363.28125 µT.
  float uT[3];
  ASSERT_TRUE(core::bmm150CompensateMicrotesla({1000, 0, 0, 6615}, kTypicalTrim, uT));
  EXPECT_FLOAT_EQ(uT[0], 363.28125f);
}

TEST(Bmm150, OverflowAndUnusableTrimGiveNoReading) {
  const float untouched = 12.5f;
  float uT[3] = {untouched, untouched, untouched};
  EXPECT_FALSE(core::bmm150CompensateMicrotesla({-4096, 0, 0, 6615}, kTypicalTrim, uT));
  EXPECT_FALSE(core::bmm150CompensateMicrotesla({0, -4096, 0, 6615}, kTypicalTrim, uT));
  EXPECT_FALSE(core::bmm150CompensateMicrotesla({0, 0, -16384, 6615}, kTypicalTrim, uT));
  EXPECT_FALSE(core::bmm150CompensateMicrotesla({0, 0, 0, 0}, kTypicalTrim, uT));
  Bmm150Trim blank = kTypicalTrim;
  blank.dig_z2 = 0;
  EXPECT_FALSE(core::bmm150CompensateMicrotesla({0, 0, 0, 6615}, blank, uT));
  for (float v : uT) EXPECT_EQ(v, untouched);
  int16_t counts[3] = {11, 22, 33};
  uint8_t regs[8];
  pack(-4096, 0, 0, 6615, regs);
  EXPECT_FALSE(core::bmm150RegistersToCounts(regs, kTypicalTrim, 312500, counts));
  EXPECT_EQ(counts[0], 11);  // the caller keeps its previous reading
}

TEST(Bmm150, CountsAreSpecUnitsOfTheSensorTable) {
  const uint32_t scale = core::kBmi270Bmm150.mag_scale_pT;
  ASSERT_EQ(scale, 312500u);  // SPEC 4.1: 0.3125 µT per count
  EXPECT_EQ(core::bmm150MicroteslaToCounts(0.3125f, scale), 1);
  EXPECT_EQ(core::bmm150MicroteslaToCounts(31.25f, scale), 100);
  EXPECT_EQ(core::bmm150MicroteslaToCounts(-48.1f, scale), -154);  // -153.92
  EXPECT_EQ(core::bmm150MicroteslaToCounts(0.15f, scale), 0);     // 0.48 counts
  EXPECT_EQ(core::bmm150MicroteslaToCounts(0.16f, scale), 1);     // 0.512 counts
  EXPECT_EQ(core::bmm150MicroteslaToCounts(1300.0f, scale), 4160);  // the full scale fits
  EXPECT_EQ(core::bmm150MicroteslaToCounts(2.0e4f, scale), INT16_MAX);
  EXPECT_EQ(core::bmm150MicroteslaToCounts(-2.0e4f, scale), INT16_MIN);
}

TEST(Bmm150, FloatPathResolvesWhatTheLibrarysWholeMicroteslaHides) {
  // Earth's field is ~25-65 µT: sweep raw x over ~0..80 µT. The library's path (fixed point,
  // whole µT, then stored as counts) moves in steps of 3.2 counts; ours in about one.
  std::set<int16_t> ours, library;
  const uint16_t rhall = 6400;
  for (int16_t raw = 0; raw <= 220; ++raw) {
    float uT[3];
    ASSERT_TRUE(core::bmm150CompensateMicrotesla({raw, 0, 0, rhall}, kTypicalTrim, uT));
    const int16_t whole_uT = libraryFixedPointX(raw, rhall, kTypicalTrim);
    EXPECT_NEAR(uT[0], whole_uT, 1.05) << "raw " << raw;  // same field, truncated there
    ours.insert(core::bmm150MicroteslaToCounts(uT[0], 312500));
    library.insert(static_cast<int16_t>(lroundf(whole_uT / 0.3125f)));
  }
  // ~0.36 µT per raw step here: every step is its own count (221 values), against ~81 whole µT.
  EXPECT_EQ(ours.size(), 221u);
  EXPECT_LE(library.size(), 82u);
  EXPECT_GE(ours.size() * 10, 25 * library.size());
}

TEST(Bmm150, AxesMapIntoTheBmi270FrameByAHalfTurnAboutX) {
  const int16_t chip[3] = {100, -200, 300};
  int16_t acc[3];
  core::bmm150AxesToBmi270(chip, acc);
  EXPECT_EQ(acc[0], 100);
  EXPECT_EQ(acc[1], 200);
  EXPECT_EQ(acc[2], -300);
  // A rotation, not a mirror: the images of the chip's unit axes still satisfy x × y = z
  // (both chips' datasheet frames are right-handed, so a correct map must keep handedness).
  int16_t ex[3], ey[3], ez[3];
  const int16_t ux[3] = {1, 0, 0}, uy[3] = {0, 1, 0}, uz[3] = {0, 0, 1};
  core::bmm150AxesToBmi270(ux, ex);
  core::bmm150AxesToBmi270(uy, ey);
  core::bmm150AxesToBmi270(uz, ez);
  EXPECT_EQ(ex[1] * ey[2] - ex[2] * ey[1], ez[0]);
  EXPECT_EQ(ex[2] * ey[0] - ex[0] * ey[2], ez[1]);
  EXPECT_EQ(ex[0] * ey[1] - ex[1] * ey[0], ez[2]);
  const int16_t extreme[3] = {INT16_MIN, INT16_MIN, INT16_MIN};
  core::bmm150AxesToBmi270(extreme, acc);
  EXPECT_EQ(acc[0], INT16_MIN);
  EXPECT_EQ(acc[1], INT16_MAX);  // saturates instead of wrapping back to -32768
  EXPECT_EQ(acc[2], INT16_MAX);
}

TEST(Bmm150, RegistersToCountsRunsTheWholeChain) {
  uint8_t regs[8];
  pack(1000, -500, 2000, 6615, regs);
  int16_t counts[3];
  ASSERT_TRUE(core::bmm150RegistersToCounts(regs, kEveryTermTrim, 312500, counts));
  const double x = referenceXy(1000, 6615, kEveryTermTrim.dig_x1, kEveryTermTrim.dig_x2, kEveryTermTrim);
  const double y = referenceXy(-500, 6615, kEveryTermTrim.dig_y1, kEveryTermTrim.dig_y2, kEveryTermTrim);
  const double z = referenceZ(2000, 6615, kEveryTermTrim);
  EXPECT_EQ(counts[0], lround(x / 0.3125));
  EXPECT_EQ(counts[1], lround(-y / 0.3125));  // chip y, negated into the BMI270's frame
  EXPECT_EQ(counts[2], lround(-z / 0.3125));
}

}  // namespace
}  // namespace moladis

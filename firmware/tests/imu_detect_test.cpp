#include "moladis/core/imu_detect.h"

#include <gtest/gtest.h>

#include <map>
#include <utility>

namespace {

using moladis::core::ImuKind;

// A bus with the given (address, register) -> value answers; every other address is silent.
class FakeBus final : public moladis::core::RegisterReader {
 public:
  std::map<std::pair<uint8_t, uint8_t>, uint8_t> regs;
  bool readRegister(uint8_t address, uint8_t reg, uint8_t* value) override {
    auto it = regs.find({address, reg});
    if (it == regs.end()) return false;
    *value = it->second;
    return true;
  }
};

TEST(ImuDetect, Lsm9ds1ByWhoAmI) {
  FakeBus bus;
  bus.regs[{0x6B, 0x0F}] = 0x68;
  EXPECT_EQ(moladis::core::detectImu(bus), ImuKind::Lsm9ds1);
}

TEST(ImuDetect, Bmi270ByChipId) {
  FakeBus bus;
  bus.regs[{0x68, 0x00}] = 0x24;
  EXPECT_EQ(moladis::core::detectImu(bus), ImuKind::Bmi270Bmm150);
  EXPECT_STREQ(moladis::core::imuKindName(ImuKind::Bmi270Bmm150), "BMI270_BMM150");
}

TEST(ImuDetect, WrongIdsAreNone) {
  FakeBus bus;
  bus.regs[{0x6B, 0x0F}] = 0x69;  // some other ST part
  bus.regs[{0x68, 0x00}] = 0x26;  // BMI26x
  EXPECT_EQ(moladis::core::detectImu(bus), ImuKind::None);
  EXPECT_STREQ(moladis::core::imuKindName(ImuKind::None), "none");
}

}  // namespace

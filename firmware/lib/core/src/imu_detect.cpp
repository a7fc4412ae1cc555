#include "moladis/core/imu_detect.h"

namespace moladis {
namespace core {

namespace {
constexpr uint8_t kLsm9ds1Address = 0x6B;
constexpr uint8_t kLsm9ds1WhoAmIReg = 0x0F;
constexpr uint8_t kLsm9ds1WhoAmI = 0x68;
constexpr uint8_t kBmi270Address = 0x68;
constexpr uint8_t kBmi270ChipIdReg = 0x00;
constexpr uint8_t kBmi270ChipId = 0x24;
}  // namespace

ImuKind detectImu(RegisterReader& bus) {
  uint8_t id = 0;
  if (bus.readRegister(kLsm9ds1Address, kLsm9ds1WhoAmIReg, &id) && id == kLsm9ds1WhoAmI) {
    return ImuKind::Lsm9ds1;
  }
  id = 0;
  if (bus.readRegister(kBmi270Address, kBmi270ChipIdReg, &id) && id == kBmi270ChipId) {
    return ImuKind::Bmi270Bmm150;
  }
  return ImuKind::None;
}

const char* imuKindName(ImuKind kind) {
  switch (kind) {
    case ImuKind::Lsm9ds1: return "LSM9DS1";
    case ImuKind::Bmi270Bmm150: return "BMI270_BMM150";
    case ImuKind::None: break;
  }
  return "none";
}

}  // namespace core
}  // namespace moladis

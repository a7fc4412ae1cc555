// Which IMU is on the board, from its identity registers, so one image runs on both the
// Nano 33 BLE (LSM9DS1) and the Nano 33 BLE Rev2 (BMI270 + BMM150) with no board macro.
#pragma once

#include <stdint.h>

namespace moladis {
namespace core {

enum class ImuKind : uint8_t { None, Lsm9ds1, Bmi270Bmm150 };

// One register read on the IMU's I2C bus; false when the address does not answer.
class RegisterReader {
 public:
  virtual bool readRegister(uint8_t address, uint8_t reg, uint8_t* value) = 0;

 protected:
  ~RegisterReader() = default;
};

// LSM9DS1: accel/gyro at 0x6B, WHO_AM_I (0x0F) = 0x68. BMI270: at 0x68, CHIP_ID (0x00) =
// 0x24. The LSM9DS1 is asked first: the BMI270's address never answers on the Nano 33 BLE.
ImuKind detectImu(RegisterReader& bus);

// "LSM9DS1", "BMI270_BMM150", "none": Device Information's Model Number.
const char* imuKindName(ImuKind kind);

}  // namespace core
}  // namespace moladis

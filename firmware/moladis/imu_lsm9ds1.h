// LSM9DS1 (Nano 33 BLE) configured through its registers: accelerometer and gyroscope at
// 476 Hz, +-16 g, +-2000 dps, through the 32-sample FIFO; magnetometer at 80 Hz, +-4 gauss.
// Counts are returned unscaled (SPEC 4.1 scale factors: 732000 ng, 70000 udps, 14000 pT).
#pragma once

#include <Wire.h>

#include "moladis/core/ports.h"

namespace moladis {

class Lsm9ds1Imu final : public core::Imu {
 public:
  explicit Lsm9ds1Imu(TwoWire& wire) : wire_(wire) {}

  // Checks WHO_AM_I and writes the configuration; false when the chip does not answer.
  bool begin();
  bool read(core::ImuReading* out) override;
  const core::SensorConfig& config() const override;

 private:
  bool writeRegister(uint8_t address, uint8_t reg, uint8_t value);
  bool readRegisters(uint8_t address, uint8_t reg, uint8_t* out, size_t len);
  void refill();

  TwoWire& wire_;
  // Half the chip's 32-sample FIFO per refill: each sample in RAM is stamped when it is read
  // out, the rest waits in the chip (and is stamped by the next refill). 16 x 24 B instead of
  // 32: the sketch's RAM budget (arduino/RAM.md) had no room for the session vault otherwise.
  static constexpr uint8_t kBatch = 16;
  core::ImuReading fifo_[kBatch] = {};
  uint8_t fifo_count_ = 0;
  uint8_t fifo_next_ = 0;
  int16_t mag_[3] = {0, 0, 0};
};

}  // namespace moladis

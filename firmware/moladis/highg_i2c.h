// The high-g add-on on the external I2C bus (`Wire`: A4 SDA, A5 SCL; firmware/README.md):
// an ADXL375 read through its 32-sample FIFO at 800 Hz, or an H3LIS331DL (no FIFO) polled at
// 1000 Hz. Counts are returned unscaled, in the part's own axes (SPEC 4.5).
#pragma once

#include <Wire.h>

#include "moladis/core/highg.h"

namespace moladis {

class HighGI2c final : public core::HighGAccel {
 public:
  explicit HighGI2c(TwoWire& wire) : wire_(wire) {}

  // Configures the part `found` by core::detectHighG; false when it does not answer.
  bool begin(const core::HighGDetection& found);
  bool read(core::HighGReading* out) override;
  const core::HighGConfig& config() const override { return *config_; }
  // H3LIS331DL: samples the loop came too late for (STATUS_REG overrun bits), since begin().
  uint32_t overruns() const { return overruns_; }

 private:
  bool writeRegister(uint8_t reg, uint8_t value);
  bool readRegisters(uint8_t reg, uint8_t* out, size_t len);
  void refillAdxl375();
  void refillH3lis();

  TwoWire& wire_;
  const core::HighGConfig* config_ = &core::kAdxl375_800Hz;
  uint8_t address_ = 0;
  core::HighGReading fifo_[32] = {};
  uint8_t fifo_count_ = 0;
  uint8_t fifo_next_ = 0;
  uint32_t overruns_ = 0;
};

}  // namespace moladis

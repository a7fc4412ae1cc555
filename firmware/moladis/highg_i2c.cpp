#include "highg_i2c.h"

#include <Arduino.h>

namespace moladis {

namespace {
// ADXL375 (datasheet rev. B, register map).
constexpr uint8_t kAdxlBwRate = 0x2C;      // 0x0D: 800 Hz output, normal power
constexpr uint8_t kAdxlPowerCtl = 0x2D;    // 0x08: measure
constexpr uint8_t kAdxlDataFormat = 0x31;  // 0x0B: the fixed +-200 g format, right-justified
constexpr uint8_t kAdxlDataX0 = 0x32;
constexpr uint8_t kAdxlFifoCtl = 0x38;     // 0x80: stream mode, the newest 32 samples kept
constexpr uint8_t kAdxlFifoStatus = 0x39;  // bits 5..0: entries
constexpr uint32_t kAdxlPeriodUs = 1250;   // 800 Hz
// H3LIS331DL (datasheet DocID 022154).
constexpr uint8_t kH3CtrlReg1 = 0x20;      // 0x3F: normal mode, 1000 Hz, x/y/z on
constexpr uint8_t kH3CtrlReg4 = 0x23;      // 0xB0: block data update, +-400 g
constexpr uint8_t kH3StatusReg = 0x27;     // bit 3 ZYXDA, bit 7 ZYXOR
constexpr uint8_t kH3OutXL = 0x28;
constexpr uint8_t kAutoIncrement = 0x80;   // register address MSB: multi-byte read

int16_t le16(const uint8_t* p) { return static_cast<int16_t>(p[0] | (p[1] << 8)); }
}  // namespace

bool HighGI2c::writeRegister(uint8_t reg, uint8_t value) {
  wire_.beginTransmission(address_);
  wire_.write(reg);
  wire_.write(value);
  return wire_.endTransmission() == 0;
}

bool HighGI2c::readRegisters(uint8_t reg, uint8_t* out, size_t len) {
  wire_.beginTransmission(address_);
  wire_.write(reg);
  if (wire_.endTransmission(false) != 0) return false;
  if (wire_.requestFrom(address_, len) != len) return false;
  for (size_t i = 0; i < len; ++i) out[i] = static_cast<uint8_t>(wire_.read());
  return true;
}

bool HighGI2c::begin(const core::HighGDetection& found) {
  const core::HighGConfig* config = core::highGConfigFor(found.kind);
  if (config == nullptr) return false;
  config_ = config;
  address_ = found.address;
  fifo_count_ = fifo_next_ = 0;
  overruns_ = 0;
  if (found.kind == core::HighGKind::Adxl375) {
    return writeRegister(kAdxlPowerCtl, 0x00) && writeRegister(kAdxlBwRate, 0x0D) &&
           writeRegister(kAdxlDataFormat, 0x0B) && writeRegister(kAdxlFifoCtl, 0x80) &&
           writeRegister(kAdxlPowerCtl, 0x08);
  }
  return writeRegister(kH3CtrlReg4, 0xB0) && writeRegister(kH3CtrlReg1, 0x3F);
}

// Every FIFO entry is one sample 1/800 s after the one before: the newest was taken at about
// the read, the others are timed back from it (per-sample timing, SPEC 4.5).
void HighGI2c::refillAdxl375() {
  uint8_t status = 0;
  if (!readRegisters(kAdxlFifoStatus, &status, 1)) return;
  const uint8_t entries = status & 0x3F;
  if (entries == 0) return;
  const uint32_t now_us = static_cast<uint32_t>(micros());
  fifo_count_ = 0;
  for (uint8_t i = 0; i < entries && i < 32; ++i) {
    uint8_t b[6];
    if (!readRegisters(kAdxlDataX0, b, sizeof b)) break;  // one entry per 6-byte read pops the FIFO
    core::HighGReading& r = fifo_[fifo_count_++];
    r.timestamp_us = now_us - static_cast<uint32_t>(entries - 1 - i) * kAdxlPeriodUs;
    for (int k = 0; k < 3; ++k) r.accel[k] = le16(b + 2 * k);
  }
  fifo_next_ = 0;
}

void HighGI2c::refillH3lis() {
  uint8_t status = 0;
  if (!readRegisters(kH3StatusReg, &status, 1) || (status & 0x08) == 0) return;
  if (status & 0x80) ++overruns_;
  uint8_t b[6];
  if (!readRegisters(kH3OutXL | kAutoIncrement, b, sizeof b)) return;
  core::HighGReading& r = fifo_[0];
  r.timestamp_us = static_cast<uint32_t>(micros());
  for (int k = 0; k < 3; ++k) r.accel[k] = le16(b + 2 * k);
  fifo_count_ = 1;
  fifo_next_ = 0;
}

bool HighGI2c::read(core::HighGReading* out) {
  if (fifo_next_ >= fifo_count_) {
    fifo_count_ = fifo_next_ = 0;
    if (config_->kind == core::HighGKind::Adxl375) {
      refillAdxl375();
    } else {
      refillH3lis();
    }
    if (fifo_count_ == 0) return false;
  }
  *out = fifo_[fifo_next_++];
  return true;
}

}  // namespace moladis

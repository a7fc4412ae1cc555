#include "imu_lsm9ds1.h"

#include <Arduino.h>
#include <stdint.h>

namespace moladis {

namespace {

constexpr uint8_t kAddrAccelGyro = 0x6B;
constexpr uint8_t kAddrMag = 0x1E;
constexpr uint8_t kWhoAmI = 0x0F;
constexpr uint8_t kWhoAmIAccelGyro = 0x68;
constexpr uint8_t kWhoAmIMag = 0x3D;

constexpr uint8_t kCtrlReg1G = 0x10;    // ODR_G | FS_G | BW_G
constexpr uint8_t kOutXLG = 0x18;
constexpr uint8_t kCtrlReg6XL = 0x20;   // ODR_XL | FS_XL | BW
constexpr uint8_t kCtrlReg8 = 0x22;     // BDU | IF_ADD_INC
constexpr uint8_t kCtrlReg9 = 0x23;     // FIFO_EN
constexpr uint8_t kOutXLXL = 0x28;
constexpr uint8_t kFifoCtrl = 0x2E;     // FMODE
constexpr uint8_t kFifoSrc = 0x2F;      // FSS: unread samples

constexpr uint8_t kCtrlReg1M = 0x20;
constexpr uint8_t kCtrlReg2M = 0x21;
constexpr uint8_t kCtrlReg3M = 0x22;
constexpr uint8_t kCtrlReg4M = 0x23;
constexpr uint8_t kStatusRegM = 0x27;
constexpr uint8_t kOutXLM = 0x28;
constexpr uint8_t kAutoIncrementM = 0x80;  // the magnetometer needs SUB(7) for burst reads

// 476 Hz (101), +-2000 dps (11), default bandwidth.
constexpr uint8_t kGyro476Hz2000dps = (0b101 << 5) | (0b11 << 3);
// 476 Hz (101), +-16 g (01: the datasheet's odd encoding), bandwidth from ODR.
constexpr uint8_t kAccel476Hz16g = (0b101 << 5) | (0b01 << 3);
constexpr uint32_t kPeriodUs = 2101;  // 1 / 476 Hz

int16_t le16(const uint8_t* p) { return static_cast<int16_t>(p[0] | (p[1] << 8)); }

}  // namespace

bool Lsm9ds1Imu::writeRegister(uint8_t address, uint8_t reg, uint8_t value) {
  wire_.beginTransmission(address);
  wire_.write(reg);
  wire_.write(value);
  return wire_.endTransmission() == 0;
}

bool Lsm9ds1Imu::readRegisters(uint8_t address, uint8_t reg, uint8_t* out, size_t len) {
  wire_.beginTransmission(address);
  wire_.write(reg);
  if (wire_.endTransmission(false) != 0) return false;
  if (wire_.requestFrom(address, len) != len) return false;
  for (size_t i = 0; i < len; ++i) out[i] = static_cast<uint8_t>(wire_.read());
  return true;
}

bool Lsm9ds1Imu::begin() {
  wire_.begin();
  wire_.setClock(400000);
  uint8_t id = 0;
  if (!readRegisters(kAddrAccelGyro, kWhoAmI, &id, 1) || id != kWhoAmIAccelGyro) return false;
  if (!readRegisters(kAddrMag, kWhoAmI, &id, 1) || id != kWhoAmIMag) return false;
  bool ok = writeRegister(kAddrAccelGyro, kCtrlReg8, 0x05);  // software reset
  delay(10);
  ok = ok && writeRegister(kAddrAccelGyro, kCtrlReg8, 0x44);  // BDU, auto-increment
  ok = ok && writeRegister(kAddrAccelGyro, kCtrlReg1G, kGyro476Hz2000dps);
  ok = ok && writeRegister(kAddrAccelGyro, kCtrlReg6XL, kAccel476Hz16g);
  // Continuous FIFO: 32 samples (67 ms) absorb an OLED update or a BLE event.
  ok = ok && writeRegister(kAddrAccelGyro, kCtrlReg9, 0x02);
  ok = ok && writeRegister(kAddrAccelGyro, kFifoCtrl, 0b110 << 5);
  // Magnetometer: temperature compensated, ultra-high performance XY and Z, 80 Hz,
  // +-4 gauss, continuous conversion.
  ok = ok && writeRegister(kAddrMag, kCtrlReg1M, 0xFC);
  ok = ok && writeRegister(kAddrMag, kCtrlReg2M, 0x00);
  ok = ok && writeRegister(kAddrMag, kCtrlReg3M, 0x00);
  ok = ok && writeRegister(kAddrMag, kCtrlReg4M, 0x0C);
  return ok;
}

const core::SensorConfig& Lsm9ds1Imu::config() const { return core::kLsm9ds1_16g; }

void Lsm9ds1Imu::refill() {
  uint8_t src = 0;
  if (!readRegisters(kAddrAccelGyro, kFifoSrc, &src, 1)) return;
  const uint8_t unread = src & 0x3F;
  if (unread == 0) return;
  uint8_t status_m = 0;
  if (readRegisters(kAddrMag, kStatusRegM, &status_m, 1) && (status_m & 0x08) != 0) {
    uint8_t m[6];
    if (readRegisters(kAddrMag, kOutXLM | kAutoIncrementM, m, 6)) {
      // The LSM9DS1's magnetometer X points opposite to its accelerometer/gyroscope X (datasheet
      // figure "Pin indicator and axes"); SPEC 4.2 sends all nine in the accel/gyro axes.
      const int16_t mx = le16(m);
      mag_[0] = mx == INT16_MIN ? INT16_MAX : static_cast<int16_t>(-mx);
      mag_[1] = le16(m + 2);
      mag_[2] = le16(m + 4);
    }
  }
  // The FIFO holds samples taken every kPeriodUs; the newest was taken about now.
  const uint32_t now_us = static_cast<uint32_t>(micros());
  fifo_count_ = 0;
  fifo_next_ = 0;
  for (uint8_t k = 0; k < unread && k < kBatch; ++k) {
    uint8_t g[6], a[6];
    if (!readRegisters(kAddrAccelGyro, kOutXLG, g, 6)) break;
    if (!readRegisters(kAddrAccelGyro, kOutXLXL, a, 6)) break;
    core::ImuReading& r = fifo_[fifo_count_++];
    r.timestamp_us = now_us - static_cast<uint32_t>(unread - 1 - k) * kPeriodUs;
    for (int i = 0; i < 3; ++i) {
      r.gyro[i] = le16(g + 2 * i);
      r.accel[i] = le16(a + 2 * i);
      r.mag[i] = mag_[i];
    }
  }
}

bool Lsm9ds1Imu::read(core::ImuReading* out) {
  if (fifo_next_ >= fifo_count_) refill();
  if (fifo_next_ >= fifo_count_) return false;
  *out = fifo_[fifo_next_++];
  return true;
}

}  // namespace moladis


// BMI270 + BMM150 (Nano 33 BLE Rev2) through Arduino_BMI270_BMM150: the library's
// configure_sensor() hook sets +-16 g, +-2000 dps at 400 Hz (the BMI270 has no 476 Hz), and
// raw counts are read with the Bosch API on the device the hook hands over. The BMM150 is read
// the same way: its raw data registers, compensated in float with the chip's trim
// (core/bmm150.h; the library's readMagneticField() rounds to whole uT), turned into SPEC
// counts of 0.3125 uT and mapped into the BMI270's axes. Samples are timed by the BMI270's own
// sensor time.
#pragma once

#include <Arduino_BMI270_BMM150.h>

#include "moladis/core/bmm150.h"
#include "moladis/core/ports.h"

namespace moladis {

class Bmi270Sensor final : public BoschSensorClass {
 public:
  explicit Bmi270Sensor(TwoWire& wire) : BoschSensorClass(wire) {}
  struct bmi2_dev* device() const { return dev_; }
  // Our configure_sensor()'s result: the library's begin() overwrites a BMI270 failure with
  // the BMM150's result, so it can report success after a failed BMI270 set-up.
  int8_t bmi270Result() const { return bmi270_result_; }
  // The BMM150 as the library set it up (bmm150_init() has read its trim), or nullptr.
  struct bmm150_dev* magnetometer() const { return bmm150_; }

 protected:
  int8_t configure_sensor(struct bmi2_dev* dev) override;
  int8_t configure_sensor(struct bmm150_dev* dev) override {
    bmm150_ = dev;
    return BoschSensorClass::configure_sensor(dev);
  }

 private:
  struct bmi2_dev* dev_ = nullptr;
  struct bmm150_dev* bmm150_ = nullptr;
  int8_t bmi270_result_ = -1;
};

class Bmi270Imu final : public core::Imu {
 public:
  explicit Bmi270Imu(TwoWire& wire) : sensor_(wire), wire_(wire) {}

  bool begin();
  bool read(core::ImuReading* out) override;
  const core::SensorConfig& config() const override;

 private:
  uint32_t sampleTimeUs(uint32_t sensor_time);
  void readMagnetometer();

  Bmi270Sensor sensor_;
  TwoWire& wire_;
  bool time_started_ = false;
  uint32_t base_us_ = 0;          // micros() at the first sample
  uint64_t ticks_ = 0;            // sensor-time ticks since the first sample
  uint32_t last_grid_ = 0;
  core::Bmm150Trim mag_trim_ = {};
  int16_t mag_[3] = {0, 0, 0};  // SPEC counts in the BMI270's axes, the latest good reading
};

// The Rev2's sensor configuration: SPEC 4.1 scale factors at 400 Hz.
extern const core::SensorConfig kBmi270Bmm150At400Hz;

}  // namespace moladis

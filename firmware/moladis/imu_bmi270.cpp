#include "imu_bmi270.h"

namespace moladis {

// The core's BMI270 entry (its scales are tested against spec.json: sensor_scales_test.cpp)
// at the 400 Hz the part really runs; copied rather than retyped so the two cannot drift.
// Safe across translation units: core::kBmi270Bmm150 is constant-initialised.
const core::SensorConfig kBmi270Bmm150At400Hz = {
    core::kBmi270Bmm150.name,           core::kBmi270Bmm150.model,
    400000u,                            core::kBmi270Bmm150.accel_range_g,
    core::kBmi270Bmm150.gyro_range_dps, core::kBmi270Bmm150.mag_range_uT,
    core::kBmi270Bmm150.accel_scale_ng, core::kBmi270Bmm150.gyro_scale_udps,
    core::kBmi270Bmm150.mag_scale_pT,   core::kBmi270Bmm150.has_mag,
    core::kBmi270Bmm150.accel_clip_counts,
};

int8_t Bmi270Sensor::configure_sensor(struct bmi2_dev* dev) {
  dev_ = dev;
  struct bmi2_int_pin_config pin = {};
  pin.pin_type = BMI2_INT1;
  pin.int_latch = BMI2_INT_NON_LATCH;
  pin.pin_cfg[0].lvl = BMI2_INT_ACTIVE_HIGH;
  pin.pin_cfg[0].od = BMI2_INT_PUSH_PULL;
  pin.pin_cfg[0].output_en = BMI2_INT_OUTPUT_ENABLE;
  pin.pin_cfg[0].input_en = BMI2_INT_INPUT_DISABLE;
  struct bmi2_sens_config cfg[2] = {};
  cfg[0].type = BMI2_ACCEL;
  cfg[0].cfg.acc.odr = BMI2_ACC_ODR_400HZ;
  cfg[0].cfg.acc.bwp = BMI2_ACC_NORMAL_AVG4;
  cfg[0].cfg.acc.filter_perf = BMI2_PERF_OPT_MODE;
  cfg[0].cfg.acc.range = BMI2_ACC_RANGE_16G;
  cfg[1].type = BMI2_GYRO;
  cfg[1].cfg.gyr.odr = BMI2_GYR_ODR_400HZ;
  cfg[1].cfg.gyr.bwp = BMI2_GYR_NORMAL_MODE;
  cfg[1].cfg.gyr.filter_perf = BMI2_PERF_OPT_MODE;
  cfg[1].cfg.gyr.range = BMI2_GYR_RANGE_2000;
  cfg[1].cfg.gyr.ois_range = BMI2_GYR_OIS_2000;
  const uint8_t sensors[2] = {BMI2_ACCEL, BMI2_GYRO};
  // Advanced power save adds ~450 us to every register access; the capture needs none of it.
  int8_t r = bmi2_set_adv_power_save(BMI2_DISABLE, dev);
  if (r == BMI2_OK) r = bmi2_set_int_pin_config(&pin, dev);
  if (r == BMI2_OK) r = bmi2_map_data_int(BMI2_DRDY_INT, BMI2_INT1, dev);
  if (r == BMI2_OK) r = bmi2_set_sensor_config(cfg, 2, dev);
  if (r == BMI2_OK) r = bmi2_sensor_enable(sensors, 2, dev);
  bmi270_result_ = r;
  return r;
}

// bmm150_init() has read the factory trim into the library's device; the compensation needs
// it for every reading, so it is copied once (same fields, same types as Bosch's struct).
static core::Bmm150Trim trimOf(const struct bmm150_dev& dev) {
  const struct bmm150_trim_registers& t = dev.trim_data;
  core::Bmm150Trim out;
  out.dig_x1 = t.dig_x1;
  out.dig_y1 = t.dig_y1;
  out.dig_x2 = t.dig_x2;
  out.dig_y2 = t.dig_y2;
  out.dig_z1 = t.dig_z1;
  out.dig_z2 = t.dig_z2;
  out.dig_z3 = t.dig_z3;
  out.dig_z4 = t.dig_z4;
  out.dig_xy1 = t.dig_xy1;
  out.dig_xy2 = t.dig_xy2;
  out.dig_xyz1 = t.dig_xyz1;
  return out;
}

bool Bmi270Imu::begin() {
  const bool library_ok = sensor_.begin() != 0;
  // begin() runs Wire1.begin(), which puts the bus back to 100 kHz: at that speed 400 Hz of
  // accel + gyro + magnetometer reads do not fit.
  wire_.setClock(400000);
  if (!library_ok || sensor_.device() == nullptr || sensor_.bmi270Result() != BMI2_OK) return false;
  // A BMM150 whose trim cannot compensate (blank NVM) would send 0 forever: report it.
  if (sensor_.magnetometer() == nullptr) return false;
  mag_trim_ = trimOf(*sensor_.magnetometer());
  if (mag_trim_.dig_xyz1 == 0 || mag_trim_.dig_z1 == 0 || mag_trim_.dig_z2 == 0) return false;
  // INTERNAL_STATUS.message == 1: the BMI270 took its configuration file (bmi270_init).
  uint8_t status = 0;
  if (bmi2_get_regs(BMI2_INTERNAL_STATUS_ADDR, &status, 1, sensor_.device()) != BMI2_OK) return false;
  return (status & 0x0F) == 0x01;
}

const core::SensorConfig& Bmi270Imu::config() const { return kBmi270Bmm150At400Hz; }

// The BMI270's sensor time (read by bmi2_get_sensor_data right after the data) is a 24-bit
// counter of 39.0625 us ticks. Samples sit on the 400 Hz grid of 64 ticks, so the sample just
// read belongs to the latest grid point at or before that time: per-sample timing from the
// sensor's own clock, not from when the loop got round to reading it.
uint32_t Bmi270Imu::sampleTimeUs(uint32_t sensor_time) {
  constexpr uint32_t kTicksPerSample = 64;  // 2.5 ms / 39.0625 us
  const uint32_t grid = sensor_time & 0xFFFFFFu & ~(kTicksPerSample - 1);
  if (!time_started_) {
    time_started_ = true;
    base_us_ = static_cast<uint32_t>(micros());
    ticks_ = 0;
  } else {
    ticks_ += (grid - last_grid_) & 0xFFFFFFu;  // wraps every 655 s
  }
  last_grid_ = grid;
  return base_us_ + static_cast<uint32_t>(ticks_ * 625u / 16u);  // 39.0625 us = 625/16
}

// The BMM150's data registers in one burst, compensated in float and mapped into the
// BMI270's axes. A failed read or an overflowing measurement keeps the previous reading
// (SPEC 4.2 repeats the latest magnetometer reading between its samples anyway).
// bmm150_get_regs() returns only its null-pointer check; the bus's own result is left in
// intf_rslt. The library's read leaves bytes it did not receive untouched, so the buffer starts
// at zero: a short read then has no hall resistance and compensates to no reading.
void Bmi270Imu::readMagnetometer() {
  struct bmm150_dev* dev = sensor_.magnetometer();
  uint8_t regs[core::kBmm150DataBytes] = {};
  if (bmm150_get_regs(core::kBmm150DataRegister, regs, sizeof regs, dev) != BMM150_OK) return;
  if (dev->intf_rslt != BMM150_OK) return;
  int16_t counts[3];
  if (core::bmm150RegistersToCounts(regs, mag_trim_, config().mag_scale_pT, counts)) {
    for (int a = 0; a < 3; ++a) mag_[a] = counts[a];
  }
}

bool Bmi270Imu::read(core::ImuReading* out) {
  if (!sensor_.accelerationAvailable()) return false;
  struct bmi2_sens_data data = {};
  if (bmi2_get_sensor_data(&data, sensor_.device()) != BMI2_OK) return false;
  out->timestamp_us = sampleTimeUs(data.sens_time);
  if (sensor_.magneticFieldAvailable()) readMagnetometer();
  out->accel[0] = data.acc.x;
  out->accel[1] = data.acc.y;
  out->accel[2] = data.acc.z;
  out->gyro[0] = data.gyr.x;
  out->gyro[1] = data.gyr.y;
  out->gyro[2] = data.gyr.z;
  for (int a = 0; a < 3; ++a) out->mag[a] = mag_[a];
  return true;
}

}  // namespace moladis


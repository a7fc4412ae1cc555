#include "calibration_mode.h"

#include <Arduino.h>

#include "board.h"
#include "moladis/core/calibration.h"
#include "moladis/core/inputs.h"

namespace moladis {

namespace {

void waitForLeftButton() {
  core::Debouncer left;
  while (!left.update(digitalRead(board::kButtonLeft) == HIGH, static_cast<uint32_t>(millis()))) {
  }
}

// Mean counts over `samples` IMU readings.
void meanCounts(core::Imu& imu, uint32_t samples, float accel[3], float gyro[3]) {
  double a[3] = {0, 0, 0}, g[3] = {0, 0, 0};
  uint32_t n = 0;
  core::ImuReading r;
  while (n < samples) {
    if (!imu.read(&r)) continue;
    for (int i = 0; i < 3; ++i) {
      a[i] += r.accel[i];
      g[i] += r.gyro[i];
    }
    ++n;
  }
  for (int i = 0; i < 3; ++i) {
    accel[i] = static_cast<float>(a[i] / n);
    gyro[i] = static_cast<float>(g[i] / n);
  }
}

void printArray(const char* name, const int32_t* v, int n) {
  for (int i = 0; i < n; ++i) {
    Serial.print("  c.");
    Serial.print(name);
    Serial.print("[");
    Serial.print(i);
    Serial.print("] = ");
    Serial.print(static_cast<long>(v[i]));
    Serial.println(";");
  }
}

}  // namespace

void runCalibrationMode(core::Imu& imu, uint32_t calibration_id) {
  Serial.begin(115200);
  frame_spec::Calibration c = core::calibrationIdentity();
  c.id = calibration_id;
  static const char* const kFaces[6] = {"+X up", "-X up", "+Y up", "-Y up", "+Z up", "-Z up"};
  float plus[3] = {0, 0, 0}, minus[3] = {0, 0, 0};
  for (int face = 0; face < 6; ++face) {
    Serial.print("Lay the device still with ");
    Serial.print(kFaces[face]);
    Serial.println(" and press the left button.");
    waitForLeftButton();
    delay(500);  // let the hand leave the device
    float accel[3], gyro[3];
    meanCounts(imu, 2 * imu.config().odr_mhz / 1000u, accel, gyro);  // 2 s
    const int axis = face / 2;
    (face % 2 == 0 ? plus : minus)[axis] = accel[axis];
    if (face == 0) core::calibrateGyroStill(gyro, &c);
  }
  if (!core::calibrateAccelSixFace(plus, minus, imu.config().accel_scale_ng, &c)) {
    Serial.println("A face read outside 0.5-1.5 g: the device was not flat. Start again.");
    return;
  }
  Serial.println("Turn the device slowly about every axis; press the left button when done.");
  int16_t lo[3] = {32767, 32767, 32767}, hi[3] = {-32768, -32768, -32768};
  core::Debouncer left;
  core::ImuReading r;
  while (!left.update(digitalRead(board::kButtonLeft) == HIGH, static_cast<uint32_t>(millis()))) {
    if (!imu.read(&r)) continue;
    for (int i = 0; i < 3; ++i) {
      if (r.mag[i] < lo[i]) lo[i] = r.mag[i];
      if (r.mag[i] > hi[i]) hi[i] = r.mag[i];
    }
  }
  if (imu.config().has_mag && !core::calibrateMagMinMax(lo, hi, &c)) {
    Serial.println("An axis barely changed: turn about all three axes. Magnetometer left as is.");
  }
  Serial.println("// Paste into firmware/moladis/device_calibration.h:");
  Serial.print("  c.id = ");
  Serial.print(static_cast<unsigned long>(c.id));
  Serial.println(";");
  int32_t v[9];
  for (int i = 0; i < 3; ++i) v[i] = c.accel_bias[i];
  printArray("accel_bias", v, 3);
  printArray("accel_gain_ppm", c.accel_gain_ppm, 3);
  for (int i = 0; i < 3; ++i) v[i] = c.gyro_bias[i];
  printArray("gyro_bias", v, 3);
  printArray("gyro_gain_ppm", c.gyro_gain_ppm, 3);
  for (int i = 0; i < 3; ++i) v[i] = c.mag_hard_iron[i];
  printArray("mag_hard_iron", v, 3);
  printArray("mag_soft_iron_ppm", c.mag_soft_iron_ppm, 9);
}

}  // namespace moladis

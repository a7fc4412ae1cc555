// Host stand-in: Arduino_BMI270_BMM150 (src/BoschSensorClass.h) and the parts of Bosch's
// BMI2 and BMM150 sensor APIs (bmi2_defs.h, bmi2.h, bmm150_defs.h) that firmware/moladis uses.
#pragma once

#include "Arduino.h"
#include "Wire.h"

#define BMI2_OK 0
#define BMI2_ENABLE UINT8_C(1)
#define BMI2_DISABLE UINT8_C(0)
#define BMI2_INTERNAL_STATUS_ADDR UINT8_C(0x21)
#define BMI2_ACCEL UINT8_C(0)
#define BMI2_GYRO UINT8_C(1)
#define BMI2_ACC_ODR_400HZ UINT8_C(0x0A)
#define BMI2_ACC_RANGE_16G UINT8_C(0x03)
#define BMI2_ACC_NORMAL_AVG4 UINT8_C(0x02)
#define BMI2_PERF_OPT_MODE UINT8_C(0x01)
#define BMI2_GYR_ODR_400HZ UINT8_C(0x0A)
#define BMI2_GYR_RANGE_2000 UINT8_C(0x00)
#define BMI2_GYR_OIS_2000 UINT8_C(0x01)
#define BMI2_GYR_NORMAL_MODE UINT8_C(0x02)
#define BMI2_INT1 UINT8_C(1)
#define BMI2_DRDY_INT UINT8_C(0xFF)
#define BMI2_INT_NON_LATCH UINT8_C(0)
#define BMI2_INT_ACTIVE_HIGH UINT8_C(1)
#define BMI2_INT_PUSH_PULL UINT8_C(0)
#define BMI2_INT_OUTPUT_ENABLE UINT8_C(1)
#define BMI2_INT_INPUT_DISABLE UINT8_C(0)

#define BMM150_OK INT8_C(0)

struct bmi2_dev;

// bmm150_defs.h: the trim the library's bmm150_init() reads, and the device holding it (only
// the members firmware/moladis touches; the real struct has more).
struct bmm150_trim_registers {
  int8_t dig_x1;
  int8_t dig_y1;
  int8_t dig_x2;
  int8_t dig_y2;
  uint16_t dig_z1;
  int16_t dig_z2;
  int16_t dig_z3;
  int16_t dig_z4;
  uint8_t dig_xy1;
  int8_t dig_xy2;
  uint16_t dig_xyz1;
};

struct bmm150_dev {
  uint8_t chip_id;
  int8_t intf_rslt;  // BMM150_INTF_RET_TYPE: the bus read's own result
  struct bmm150_trim_registers trim_data;
};

struct bmi2_accel_config {
  uint8_t odr;
  uint8_t bwp;
  uint8_t filter_perf;
  uint8_t range;
};

struct bmi2_gyro_config {
  uint8_t odr;
  uint8_t bwp;
  uint8_t filter_perf;
  uint8_t ois_range;
  uint8_t range;
  uint8_t noise_perf;
};

union bmi2_sens_config_types {
  struct bmi2_accel_config acc;
  struct bmi2_gyro_config gyr;
};

struct bmi2_sens_config {
  uint8_t type;
  union bmi2_sens_config_types cfg;
};

struct bmi2_sens_axes_data {
  int16_t x;
  int16_t y;
  int16_t z;
};

struct bmi2_sens_data {
  struct bmi2_sens_axes_data acc;
  struct bmi2_sens_axes_data gyr;
  uint32_t sens_time;
};

struct bmi2_pin_config {
  uint8_t output_en;
  uint8_t od;
  uint8_t lvl;
  uint8_t input_en;
};

struct bmi2_int_pin_config {
  uint8_t pin_type;
  uint8_t int_latch;
  struct bmi2_pin_config pin_cfg[2];
};

extern "C" {
int8_t bmi2_set_sensor_config(struct bmi2_sens_config* sens_cfg, uint8_t n_sens, struct bmi2_dev* dev);
int8_t bmi2_sensor_enable(const uint8_t* sens_list, uint8_t n_sens, struct bmi2_dev* dev);
int8_t bmi2_set_adv_power_save(uint8_t enable, struct bmi2_dev* dev);
int8_t bmi2_get_regs(uint8_t reg_addr, uint8_t* data, uint16_t len, struct bmi2_dev* dev);
int8_t bmi2_get_sensor_data(struct bmi2_sens_data* data, struct bmi2_dev* dev);
int8_t bmi2_set_int_pin_config(const struct bmi2_int_pin_config* int_cfg, struct bmi2_dev* dev);
int8_t bmi2_map_data_int(uint8_t data_int, uint8_t int_pin, struct bmi2_dev* dev);
int8_t bmm150_get_regs(uint8_t reg_addr, uint8_t* reg_data, uint32_t len, struct bmm150_dev* dev);
}

typedef enum {
  BOSCH_ACCELEROMETER_ONLY,
  BOSCH_MAGNETOMETER_ONLY,
  BOSCH_ACCEL_AND_MAGN
} CfgBoshSensor_t;

class BoschSensorClass {
 public:
  BoschSensorClass(TwoWire& wire = Wire);
  ~BoschSensorClass() {}
  void setContinuousMode();
  void oneShotMode();
  int begin(CfgBoshSensor_t cfg = BOSCH_ACCEL_AND_MAGN);
  void end();
  virtual int readAcceleration(float& x, float& y, float& z);
  virtual int accelerationAvailable();
  virtual float accelerationSampleRate();
  virtual int readGyroscope(float& x, float& y, float& z);
  virtual int gyroscopeAvailable();
  virtual int readMagneticField(float& x, float& y, float& z);
  virtual int magneticFieldAvailable();

 protected:
  virtual int8_t configure_sensor(struct bmm150_dev* dev);
  virtual int8_t configure_sensor(struct bmi2_dev* dev);
};

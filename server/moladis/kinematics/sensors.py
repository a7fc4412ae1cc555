"""Sensor models: full-scale ranges, int16 scale factors, saturation and error budgets.

One table, used by the simulator (to make captures) and documented for the firmware and the
C++ device simulator (which turns a capture CSV back into int16 counts with these scales).
"""

from __future__ import annotations

from dataclasses import dataclass

ODR_HZ = 476.0  # every model runs at the LSM9DS1's 476 Hz accelerometer/gyroscope rate
INT16_MAX = 32767


@dataclass(frozen=True)
class SensorModel:
    name: str
    description: str
    accel_range_g: float  # nominal full-scale setting
    accel_clip_g: float  # where the output really saturates (LSM9DS1 "16 g" saturates near 20 g)
    accel_g_per_lsb: float
    gyro_range_dps: float
    gyro_dps_per_lsb: float
    has_mag: bool
    mag_ut_per_lsb: float  # 0 when there is no magnetometer
    accel_noise_g: float  # white noise, one sigma per sample at ODR_HZ
    gyro_noise_dps: float
    mag_noise_ut: float
    odr_hz: float = ODR_HZ
    accel_scale_sigma: float = 0.003  # per-axis sensitivity error left after factory trim
    accel_bias_sigma_g: float = 0.006  # residual zero-g offset

    @property
    def accel_clip_counts(self) -> int:
        return min(INT16_MAX, round(self.accel_clip_g / self.accel_g_per_lsb))

    @property
    def gyro_clip_counts(self) -> int:
        # Gyroscopes in this table saturate at the int16 limit, a little above the nominal range.
        return INT16_MAX


SENSOR_MODELS: dict[str, SensorModel] = {
    model.name: model
    for model in (
        SensorModel(
            name="lsm9ds1_8g",
            description="LSM9DS1 at +-8 g (the thesis setting), +-2000 dps, magnetometer +-4 gauss",
            accel_range_g=8.0,
            accel_clip_g=8.0,
            accel_g_per_lsb=0.000244,
            gyro_range_dps=2000.0,
            gyro_dps_per_lsb=0.07,
            has_mag=True,
            mag_ut_per_lsb=0.014,
            accel_noise_g=0.0030,
            gyro_noise_dps=0.10,
            mag_noise_ut=0.4,
        ),
        SensorModel(
            name="lsm9ds1_16g",
            description="LSM9DS1 at +-16 g (saturates near 20 g), +-2000 dps, magnetometer +-4 gauss",
            accel_range_g=16.0,
            accel_clip_g=20.0,
            accel_g_per_lsb=0.000732,
            gyro_range_dps=2000.0,
            gyro_dps_per_lsb=0.07,
            has_mag=True,
            mag_ut_per_lsb=0.014,
            accel_noise_g=0.0035,
            gyro_noise_dps=0.10,
            mag_noise_ut=0.4,
        ),
        SensorModel(
            name="bmi270",
            description="BMI270 at +-16 g, +-2000 dps, with BMM150 magnetometer (Nano 33 BLE Rev2)",
            accel_range_g=16.0,
            accel_clip_g=16.0,
            accel_g_per_lsb=1.0 / 2048.0,
            gyro_range_dps=2000.0,
            gyro_dps_per_lsb=1.0 / 16.4,
            has_mag=True,
            mag_ut_per_lsb=0.3125,  # BMM150 counts as SPEC 4.1 sends them (312500 pT)
            accel_noise_g=0.0025,
            gyro_noise_dps=0.08,
            mag_noise_ut=0.6,
        ),
        SensorModel(
            name="lsm6dso32",
            description="LSM6DSO32 at +-32 g, +-2000 dps, no magnetometer",
            accel_range_g=32.0,
            accel_clip_g=32.0,
            accel_g_per_lsb=0.000976,
            gyro_range_dps=2000.0,
            gyro_dps_per_lsb=0.07,
            has_mag=False,
            mag_ut_per_lsb=0.0,
            accel_noise_g=0.0030,
            gyro_noise_dps=0.08,
            mag_noise_ut=0.0,
        ),
        SensorModel(
            name="highg",
            description="high-g accelerometer (ADXL375 class, +-200 g, 49 mg/LSB) with a +-2000 dps gyro",
            accel_range_g=200.0,
            accel_clip_g=200.0,
            accel_g_per_lsb=0.049,
            gyro_range_dps=2000.0,
            gyro_dps_per_lsb=0.07,
            has_mag=False,
            mag_ut_per_lsb=0.0,
            accel_noise_g=0.06,
            gyro_noise_dps=0.10,
            mag_noise_ut=0.0,
        ),
    )
}

DEFAULT_SENSOR = "lsm9ds1_16g"

# The high-g add-on (issue 14): a second accelerometer beside the IMU, sampled at the IMU's
# instants. Not an IMU of its own (no gyro), so not in SENSOR_MODELS; a capture names it as
# "<imu>+<add-on>", e.g. "lsm9ds1_16g+adxl375".
HIGHG_ADDONS: dict[str, SensorModel] = {
    "adxl375": SensorModel(
        name="adxl375",
        description="ADXL375 on the Nano's I2C, +-200 g, 13-bit (49 mg/LSB)",
        accel_range_g=200.0,
        accel_clip_g=200.0,
        accel_g_per_lsb=0.049,
        gyro_range_dps=0.0,
        gyro_dps_per_lsb=1.0,
        has_mag=False,
        mag_ut_per_lsb=0.0,
        # Datasheet noise density ~5 mg/sqrt(Hz) x sqrt(1.6 x 238 Hz bandwidth at this rate).
        accel_noise_g=0.10,
        gyro_noise_dps=0.0,
        mag_noise_ut=0.0,
        # Sensitivity is specified as 18.4-22.6 LSB/g (about +-10 %) and the 0 g offset to a few
        # hundred mg; what is left after the six-position bench calibration the firmware README
        # asks for (1 g steps on a 49 mg LSB): 0.5 % and 0.05 g. The pipeline fits the offset again.
        accel_scale_sigma=0.005,
        accel_bias_sigma_g=0.05,
    ),
}
MOUNT_MISALIGNMENT_SIGMA_DEG = 2.0  # per axis: a breakout glued beside the Nano by hand
# Where the add-on's chip sits relative to the IMU's (IMU frame, m): beside the 18 mm wide board.
MOUNT_OFFSET_M = (0.0, 0.022, 0.0)
MOUNT_OFFSET_SIGMA_M = (0.008, 0.004, 0.004)
SENSOR_PAIRS = ("lsm9ds1_16g+adxl375", "bmi270+adxl375")


def split_sensor(name: str) -> tuple[SensorModel, SensorModel | None]:
    """'bmi270+adxl375' -> (the IMU's model, the add-on's model); a plain name has no add-on."""
    imu, _, addon = name.partition("+")
    if not addon:
        return sensor_model(imu), None
    if addon not in HIGHG_ADDONS:
        raise ValueError(f"unknown high-g add-on {addon!r}: expected one of {', '.join(HIGHG_ADDONS)}")
    return sensor_model(imu), HIGHG_ADDONS[addon]


def sensor_model(name: str) -> SensorModel:
    try:
        return SENSOR_MODELS[name]
    except KeyError:
        known = ", ".join(SENSOR_MODELS)
        raise ValueError(f"unknown sensor model {name!r}: expected one of {known}") from None

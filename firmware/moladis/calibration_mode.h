// Calibration mode (both buttons held at power-on): guides the procedure over the USB serial
// monitor and the OLED, and prints the calibration as code for device_calibration.h.
// Six still faces for the accelerometer (the thesis's DIY_Calibration_Accelerometer method),
// the first face also gives the gyroscope bias, and slow turns about every axis give the
// magnetometer's hard iron and a diagonal soft iron (the thesis's min/max method, Anexo IV).
#pragma once

#include "moladis/core/ports.h"

namespace moladis {

// Runs until the procedure is done (it blocks: nothing else runs in this mode).
void runCalibrationMode(core::Imu& imu, uint32_t calibration_id);

}  // namespace moladis

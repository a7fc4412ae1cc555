// MOLADIS portable core, as an Arduino library: the sketch includes this header so the IDE
// and arduino-cli find the library (they match includes against a library's top-level
// headers); the code itself includes "moladis/core/....h".
#pragma once

#include <moladis_frame_spec.h>

#include "moladis/core/device.h"
#include "moladis/core/imu_detect.h"
#include "moladis/core/inputs.h"

// MOLADIS frame spec codec (shared/frame_spec/SPEC.md), as an Arduino library: the sketch
// includes this header so the IDE and arduino-cli find the library; the code itself
// includes "moladis/frame_spec/....h".
#pragma once

#include "moladis/frame_spec/frame_spec.h"

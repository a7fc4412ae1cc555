// Everything of the MOLADIS frame spec v1 codec (shared/frame_spec/SPEC.md).
#pragma once

#include "moladis/frame_spec/byte_order.h"
#include "moladis/frame_spec/control_command.h"
#include "moladis/frame_spec/crc32.h"
#include "moladis/frame_spec/frame_result.h"
#include "moladis/frame_spec/legacy.h"
#include "moladis/frame_spec/log_decoder.h"
#include "moladis/frame_spec/log_reassembler.h"
#include "moladis/frame_spec/session.h"
#include "moladis/frame_spec/session_encoder.h"
#include "moladis/frame_spec/signature.h"
#include "moladis/frame_spec/status.h"
#include "moladis/frame_spec/throw_summary.h"

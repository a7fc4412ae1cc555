// What codec.cpp and codec_json_read.cpp share (the codec was one file before it passed 800 lines).
#pragma once

namespace moladis {
namespace frame_spec {
namespace host {
namespace detail {

int hexDigit(unsigned char c);  // 0..15 for a hex digit, else -1

}  // namespace detail
}  // namespace host
}  // namespace frame_spec
}  // namespace moladis

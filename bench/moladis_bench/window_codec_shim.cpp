// A C entry point to the device's window codec (firmware/lib/core/src/window_codec.cpp) for
// bench_ring_codec.py, which checks its numpy twin of the encoded size against it block by
// block. Built by that bench (--check-cpp) with the host compiler:
//   g++ -O2 -shared -fPIC -I firmware/lib/core/src -I firmware/lib/frame_spec/src \
//       bench/moladis_bench/window_codec_shim.cpp firmware/lib/core/src/window_codec.cpp -o X.so
#include <stdint.h>

#include "moladis/core/window_codec.h"

extern "C" uint32_t moladis_window_encode(const moladis::core::PackedSample* samples, uint32_t count,
                                          uint8_t* out, uint32_t capacity) {
  return moladis::core::windowEncode(samples, count, out, capacity);
}

extern "C" uint32_t moladis_window_encoded_bytes_max(uint32_t count) {
  return moladis::core::windowEncodedBytesMax(count);
}

extern "C" uint32_t moladis_packed_sample_bytes() { return sizeof(moladis::core::PackedSample); }

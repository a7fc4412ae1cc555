// Lossless compression of a capture window (PackedSample, 20 B a sample; the add-on's 6 B
// HighGSample) for the session vault.
//
// Per channel (dt_us, accel xyz, gyro xyz, mag xyz), a linear predictor (dt: the previous value;
// the others: 2 x[n-1] - x[n-2], a constant slope) leaves a small residual on signals sampled at
// 476 Hz; residuals are zigzagged and Rice-coded in blocks of kWindowCodecBlock samples, each
// block with its own Rice parameter (4 bits) chosen as the cheapest. A residual whose quotient
// would pass 15 ones is escaped (16 ones, then 17 raw bits), so no sample costs more than 33 bits
// and the worst case is bounded (windowEncodedBytesMax). Integer-only: no FPU, no tables.
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "moladis/core/capture_store.h"

namespace moladis {
namespace core {

constexpr uint32_t kWindowCodecBlock = 32;
constexpr uint32_t kWindowChannels = 10;

// Bytes the encoder may need for `samples` samples at worst (every residual escaped).
constexpr uint32_t windowEncodedBytesMax(uint32_t samples) {
  return (samples * kWindowChannels * 33u + (samples / kWindowCodecBlock + 1u) * kWindowChannels * 4u) / 8u + 8u;
}

// Writes the compressed window into out[0..capacity); returns its length, 0 when it does not fit.
uint32_t windowEncode(const PackedSample* samples, uint32_t count, uint8_t* out, uint32_t capacity);

// Decodes exactly `count` samples from in[0..len); false when the bytes run out first or a
// code is malformed (a CRC in the vault catches corruption before this runs).
bool windowDecode(const uint8_t* in, uint32_t len, PackedSample* samples, uint32_t count);

// The same code for the high-g add-on's window (its 3 channels, each predicted by a constant
// slope): the session vault keeps a detected throw's add-on samples with its IMU samples.
uint32_t highgWindowEncode(const frame_spec::HighGSample* samples, uint32_t count, uint8_t* out, uint32_t capacity);
bool highgWindowDecode(const uint8_t* in, uint32_t len, frame_spec::HighGSample* samples, uint32_t count);

}  // namespace core
}  // namespace moladis

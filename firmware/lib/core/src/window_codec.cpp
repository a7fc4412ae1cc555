#include "moladis/core/window_codec.h"

namespace moladis {
namespace core {

namespace {

constexpr uint32_t kEscapeOnes = 16;  // quotient at which a residual is sent raw
constexpr uint32_t kRawBits = 17;     // a zigzagged int16 residual of order 2 fits 17 bits + 1

int32_t channel(const PackedSample& s, uint32_t c) {
  if (c == 0) return s.dt_us;
  if (c < 4) return s.accel[c - 1];
  if (c < 7) return s.gyro[c - 4];
  return s.mag[c - 7];
}

void setChannel(PackedSample* s, uint32_t c, int32_t v) {
  if (c == 0) {
    s->dt_us = static_cast<uint16_t>(v);
  } else if (c < 4) {
    s->accel[c - 1] = static_cast<int16_t>(v);
  } else if (c < 7) {
    s->gyro[c - 4] = static_cast<int16_t>(v);
  } else {
    s->mag[c - 7] = static_cast<int16_t>(v);
  }
}

// Prediction from the two previous values of the channel (0 before the start).
int32_t predict(uint32_t c, uint32_t n, int32_t prev1, int32_t prev2) {
  if (n == 0) return 0;
  if (c == 0 || n == 1) return prev1;
  return 2 * prev1 - prev2;
}

// Residuals are taken modulo 2^16 and recentred, so they always fit 17 bits zigzagged.
uint32_t zigzag(int32_t r) {
  r = static_cast<int16_t>(static_cast<uint16_t>(r));
  return (static_cast<uint32_t>(r) << 1) ^ static_cast<uint32_t>(r >> 31);
}
int32_t unzigzag(uint32_t z) { return static_cast<int32_t>(z >> 1) ^ -static_cast<int32_t>(z & 1u); }

uint32_t riceBits(uint32_t z, uint32_t k) {
  const uint32_t q = z >> k;
  return q >= kEscapeOnes ? kEscapeOnes + kRawBits : q + 1 + k;
}

class BitWriter {
 public:
  BitWriter(uint8_t* out, uint32_t capacity) : out_(out), capacity_(capacity) {}
  void put(uint32_t value, uint32_t bits) {
    for (uint32_t i = bits; i-- > 0;) bit((value >> i) & 1u);
  }
  void ones(uint32_t n) {
    for (uint32_t i = 0; i < n; ++i) bit(1);
  }
  uint32_t finish() {
    if (used_ > 0) put(0, 8 - used_);
    return ok_ ? length_ : 0;
  }

 private:
  void bit(uint32_t b) {
    if (!ok_) return;
    acc_ = static_cast<uint8_t>((acc_ << 1) | b);
    if (++used_ == 8) {
      if (length_ >= capacity_) {
        ok_ = false;
        return;
      }
      out_[length_++] = acc_;
      used_ = 0;
      acc_ = 0;
    }
  }
  uint8_t* out_;
  uint32_t capacity_;
  uint32_t length_ = 0;
  uint8_t acc_ = 0;
  uint32_t used_ = 0;
  bool ok_ = true;
};

class BitReader {
 public:
  BitReader(const uint8_t* in, uint32_t len) : in_(in), bits_(len * 8u) {}
  bool get(uint32_t bits, uint32_t* out) {
    uint32_t v = 0;
    for (uint32_t i = 0; i < bits; ++i) {
      if (pos_ >= bits_) return false;
      v = (v << 1) | ((in_[pos_ >> 3] >> (7u - (pos_ & 7u))) & 1u);
      ++pos_;
    }
    *out = v;
    return true;
  }

 private:
  const uint8_t* in_;
  uint32_t bits_;
  uint32_t pos_ = 0;
};

// A sample type's channels: PackedSample (dt predicted by the previous value, the rest by a
// constant slope) and the add-on's HighGSample (3 accelerometer channels, a constant slope).
struct PackedChannels {
  using Sample = PackedSample;
  static constexpr uint32_t kCount = kWindowChannels;
  static int32_t get(const Sample& s, uint32_t c) { return channel(s, c); }
  static void set(Sample* s, uint32_t c, int32_t v) {
    setChannel(s, c, c == 0 ? static_cast<int32_t>(static_cast<uint16_t>(v)) : static_cast<int32_t>(static_cast<int16_t>(v)));
  }
  static int32_t predicted(uint32_t c, uint32_t n, int32_t p1, int32_t p2) { return predict(c, n, p1, p2); }
};

struct HighGChannels {
  using Sample = frame_spec::HighGSample;
  static constexpr uint32_t kCount = 3;
  static int32_t get(const Sample& s, uint32_t c) { return s.accel[c]; }
  static void set(Sample* s, uint32_t c, int32_t v) { s->accel[c] = static_cast<int16_t>(v); }
  static int32_t predicted(uint32_t, uint32_t n, int32_t p1, int32_t p2) {
    return n == 0 ? 0 : (n == 1 ? p1 : 2 * p1 - p2);
  }
};

template <typename C>
uint32_t encodeChannels(const typename C::Sample* samples, uint32_t count, uint8_t* out, uint32_t capacity) {
  BitWriter w(out, capacity);
  for (uint32_t c = 0; c < C::kCount; ++c) {
    for (uint32_t start = 0; start < count; start += kWindowCodecBlock) {
      const uint32_t end = start + kWindowCodecBlock < count ? start + kWindowCodecBlock : count;
      uint32_t z[kWindowCodecBlock];
      for (uint32_t n = start; n < end; ++n) {
        const int32_t p1 = n >= 1 ? C::get(samples[n - 1], c) : 0;
        const int32_t p2 = n >= 2 ? C::get(samples[n - 2], c) : 0;
        z[n - start] = zigzag(C::get(samples[n], c) - C::predicted(c, n, p1, p2));
      }
      uint32_t best_k = 0;
      uint32_t best_bits = 0xFFFFFFFFu;
      for (uint32_t k = 0; k < 16; ++k) {
        uint32_t bits = 0;
        for (uint32_t i = 0; i < end - start; ++i) bits += riceBits(z[i], k);
        if (bits < best_bits) {
          best_bits = bits;
          best_k = k;
        }
      }
      w.put(best_k, 4);
      for (uint32_t i = 0; i < end - start; ++i) {
        const uint32_t q = z[i] >> best_k;
        if (q >= kEscapeOnes) {
          w.ones(kEscapeOnes);
          w.put(z[i], kRawBits);
        } else {
          w.ones(q);
          w.put(0, 1);
          w.put(z[i] & ((1u << best_k) - 1u), best_k);
        }
      }
    }
  }
  return w.finish();
}

template <typename C>
bool decodeChannels(const uint8_t* in, uint32_t len, typename C::Sample* samples, uint32_t count) {
  BitReader r(in, len);
  for (uint32_t c = 0; c < C::kCount; ++c) {
    for (uint32_t start = 0; start < count; start += kWindowCodecBlock) {
      const uint32_t end = start + kWindowCodecBlock < count ? start + kWindowCodecBlock : count;
      uint32_t k = 0;
      if (!r.get(4, &k)) return false;
      for (uint32_t n = start; n < end; ++n) {
        uint32_t q = 0;
        uint32_t b = 0;
        while (q < kEscapeOnes) {
          if (!r.get(1, &b)) return false;
          if (b == 0) break;
          ++q;
        }
        uint32_t z = 0;
        if (q >= kEscapeOnes) {
          if (!r.get(kRawBits, &z)) return false;
        } else {
          uint32_t low = 0;
          if (!r.get(k, &low)) return false;
          z = (q << k) | low;
        }
        const int32_t p1 = n >= 1 ? C::get(samples[n - 1], c) : 0;
        const int32_t p2 = n >= 2 ? C::get(samples[n - 2], c) : 0;
        C::set(&samples[n], c, C::predicted(c, n, p1, p2) + unzigzag(z));
      }
    }
  }
  return true;
}

}  // namespace

uint32_t windowEncode(const PackedSample* samples, uint32_t count, uint8_t* out, uint32_t capacity) {
  return encodeChannels<PackedChannels>(samples, count, out, capacity);
}

bool windowDecode(const uint8_t* in, uint32_t len, PackedSample* samples, uint32_t count) {
  return decodeChannels<PackedChannels>(in, len, samples, count);
}

uint32_t highgWindowEncode(const frame_spec::HighGSample* samples, uint32_t count, uint8_t* out, uint32_t capacity) {
  return encodeChannels<HighGChannels>(samples, count, out, capacity);
}

bool highgWindowDecode(const uint8_t* in, uint32_t len, frame_spec::HighGSample* samples, uint32_t count) {
  return decodeChannels<HighGChannels>(in, len, samples, count);
}

}  // namespace core
}  // namespace moladis

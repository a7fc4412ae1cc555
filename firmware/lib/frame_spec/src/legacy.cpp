#include "moladis/frame_spec/legacy.h"

#include "moladis/frame_spec/byte_order.h"

namespace moladis {
namespace frame_spec {
namespace {

bool isDigit(uint8_t c) { return c >= '0' && c <= '9'; }

// Matches ^ *-?[0-9]+\.[0-9]{2}$ over exactly 5 bytes; the value in hundredths.
bool parseField(const uint8_t* f, int32_t* hundredths) {
  if (f[2] != '.' || !isDigit(f[3]) || !isDigit(f[4])) return false;
  // Bytes 0..1 are ` *-?[0-9]+`: spaces, an optional minus, then at least one digit.
  size_t i = 0;
  while (i < 2 && f[i] == ' ') ++i;
  bool negative = false;
  if (i < 2 && f[i] == '-') {
    negative = true;
    ++i;
  }
  if (i == 2) return false;  // no integer digit
  int32_t whole = 0;
  for (; i < 2; ++i) {
    if (!isDigit(f[i])) return false;
    whole = whole * 10 + (f[i] - '0');
  }
  const int32_t value = whole * 100 + (f[3] - '0') * 10 + (f[4] - '0');
  *hundredths = negative ? -value : value;
  return true;
}

}  // namespace

FrameError legacyFrameDecode(const uint8_t* frame, size_t len, LegacySample* sample) {
  if (len != kLegacyFrameBytes) return frameError(FrameResult::LegacyBadLength, 0);
  int32_t v[4];
  for (uint32_t i = 0; i < 4; ++i) {
    if (!parseField(frame + i * kLegacyFieldChars, &v[i])) {
      return frameError(FrameResult::LegacyMalformed, static_cast<uint32_t>(i * kLegacyFieldChars));
    }
  }
  *sample = LegacySample{v[0], v[1], v[2], v[3]};
  return frameOk();
}

FrameError legacyFrameEncode(const LegacySample& sample, uint8_t out[kLegacyFrameBytes]) {
  const int32_t v[4] = {sample.x_cm, sample.y_cm, sample.z_cm, sample.speed_cmps};
  for (uint32_t i = 0; i < 4; ++i) {
    if (v[i] < -999 || v[i] > 9999) return frameError(FrameResult::ValueOutOfRange, i);
  }
  for (uint32_t i = 0; i < 4; ++i) {
    uint8_t* f = out + i * kLegacyFieldChars;
    const uint32_t a = static_cast<uint32_t>(v[i] < 0 ? -v[i] : v[i]);
    // Right-aligned: digits from the end, then the sign, then spaces.
    f[4] = static_cast<uint8_t>('0' + a % 10);
    f[3] = static_cast<uint8_t>('0' + a / 10 % 10);
    f[2] = '.';
    f[1] = static_cast<uint8_t>('0' + a / 100 % 10);
    f[0] = a >= 1000 ? static_cast<uint8_t>('0' + a / 1000) : ' ';
    if (v[i] < 0) f[0] = '-';
  }
  return frameOk();
}

LegacyDecodeResult legacyLogDecode(const uint8_t* log, size_t log_size, LegacyVisitor& visitor) {
  const uint32_t len = static_cast<uint32_t>(log_size);
  if (len == 0) return LegacyDecodeResult{frameError(FrameResult::EmptyLog, 0), 0};
  uint32_t records = 0;
  for (uint32_t o = 0; o < len; ++records) {
    if (len - o < 2) return LegacyDecodeResult{frameError(FrameResult::Truncated, o), 0};
    const uint32_t l = readU16(log + o);
    if (l != kLegacyFrameBytes) return LegacyDecodeResult{frameError(FrameResult::LegacyBadLength, o), 0};
    if (l + 2 > len - o) return LegacyDecodeResult{frameError(FrameResult::Truncated, o), 0};
    o += 2 + l;
  }
  // Every record is 22 bytes now, so record i starts at 22 * i.
  for (uint32_t i = 0; i < records; ++i) {
    const uint32_t value = i * (2 + kLegacyFrameBytes) + 2;
    LegacySample s;
    const FrameError e = legacyFrameDecode(log + value, kLegacyFrameBytes, &s);
    if (!e.ok()) return LegacyDecodeResult{frameError(e.result, value + e.offset), 0};
    visitor.onLegacySample(i, s);
  }
  return LegacyDecodeResult{frameOk(), records};
}

}  // namespace frame_spec
}  // namespace moladis

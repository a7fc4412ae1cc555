#include "moladis/frame_spec/log_decoder.h"

#include <string.h>

#include "moladis/frame_spec/byte_order.h"
#include "moladis/frame_spec/crc32.h"

namespace moladis {
namespace frame_spec {
namespace {

constexpr uint32_t kNoRecord = 0xFFFFFFFFu;
constexpr uint32_t kRecordPrefixBytes = 2 + kSeqBytes;  // u16 length + u16 seq

// The session stream, read in place: stream byte p is in the record of seq p / chunk_bytes,
// so nothing is concatenated (SPEC 5.1 step 5 maps positions back to log offsets the same way).
class Stream final : public StreamBytes {
 public:
  Stream(const uint8_t* log, const uint32_t* slots, uint32_t chunk_bytes, uint32_t len)
      : log_(log), slots_(slots), chunk_bytes_(chunk_bytes), len_(len) {}

  uint32_t len() const { return len_; }
  uint32_t logOffset(uint32_t p) const { return slots_[p / chunk_bytes_] + kRecordPrefixBytes + p % chunk_bytes_; }

  // Copies [p, p+n), which must lie inside the stream.
  void read(uint32_t p, uint8_t* out, uint32_t n) const override {
    while (n > 0) {
      const uint32_t within = p % chunk_bytes_;
      uint32_t take = chunk_bytes_ - within;
      if (take > n) take = n;
      memcpy(out, log_ + slots_[p / chunk_bytes_] + kRecordPrefixBytes + within, take);
      out += take;
      p += take;
      n -= take;
    }
  }

  uint32_t crcOfPrefix(uint32_t n) const {
    Crc32 crc;
    for (uint32_t p = 0; p < n;) {
      uint32_t take = chunk_bytes_;
      if (take > n - p) take = n - p;
      crc.update(log_ + slots_[p / chunk_bytes_] + kRecordPrefixBytes, take);
      p += take;
    }
    return crc.value();
  }

 private:
  const uint8_t* log_;
  const uint32_t* slots_;
  uint32_t chunk_bytes_;
  uint32_t len_;
};

LogDecodeResult fail(FrameResult result, uint32_t offset) {
  return LogDecodeResult{frameError(result, offset), 0, 0};
}

// Frames of SPEC 5.1 step 5, in stream order.
class FrameReader {
 public:
  FrameReader(const Stream& stream, uint32_t log_len, SessionVisitor& visitor)
      : s_(stream), log_len_(log_len), visitor_(visitor) {}

  FrameError run() {
    uint32_t p = 0;
    for (;;) {
      if (p == s_.len()) return frameError(FrameResult::Incomplete, log_len_);
      const uint32_t at = s_.logOffset(p);
      const uint32_t left = s_.len() - p;
      if (left < kFrameHeaderBytes) return frameError(FrameResult::Truncated, at);
      uint8_t fh[kFrameHeaderBytes];
      s_.read(p, fh, kFrameHeaderBytes);
      const uint8_t type = fh[0];
      const uint32_t len = readU16(fh + 1);
      if (kFrameHeaderBytes + len > left) return frameError(FrameResult::Truncated, at);
      if (!have_header_ && type != static_cast<uint8_t>(FrameType::SessionHeader)) {
        return frameError(FrameResult::MissingHeader, at);
      }
      // Type 5 exists only in a spec_version 2 session; in a v1 session it is unknown, as it is
      // to a v1 decoder.
      const uint8_t last_type = (have_header_ && header_.hasHighG()) ? 0x05 : 0x04;
      if ((type < 0x01 || type > last_type) && type != kSignatureFrameType) {
        return frameError(FrameResult::UnknownFrameType, at);
      }
      const FrameType ft = static_cast<FrameType>(type);
      if ((ft == FrameType::SessionHeader && have_header_) ||
          (ft == FrameType::RawSamples && (in_trajectory_ || in_highg_)) ||
          (ft == FrameType::HighGSamples && in_trajectory_) ||
          (ft == FrameType::Trajectory && header_.traj_stride == 0) ||
          // SPEC 13: only the SessionEnd after the Signature, which the header's flag announces.
          (signed_seen_ && ft != FrameType::SessionEnd) || (ft == FrameType::Signature && !header_.isSigned()) ||
          (ft == FrameType::SessionEnd && header_.isSigned() && !signed_seen_)) {
        return frameError(FrameResult::UnexpectedFrame, at);
      }
      const uint32_t body = p + kFrameHeaderBytes;
      FrameResult r = FrameResult::Ok;
      switch (ft) {
        case FrameType::SessionHeader: r = header(body, len); break;
        case FrameType::RawSamples: r = samples(body, len, false); break;
        case FrameType::Trajectory: r = samples(body, len, true); break;
        case FrameType::HighGSamples: r = highg(body, len); break;
        case FrameType::Signature: r = signature(p, body, len); break;
        case FrameType::SessionEnd: {
          r = end(p, len);
          if (r != FrameResult::Ok) return frameError(r, at);
          const uint32_t after = body + kEndBodyBytes;
          if (after < s_.len()) return frameError(FrameResult::TrailingData, s_.logOffset(after));
          visitor_.onEnd(end_);
          return frameOk();
        }
      }
      if (r != FrameResult::Ok) return frameError(r, at);
      p = body + len;
    }
  }

 private:
  FrameResult header(uint32_t body, uint32_t len) {
    if (len < 1) return FrameResult::BadLength;
    uint8_t bytes[kHeaderV2BodyBytes];
    s_.read(body, bytes, 1);
    if (bytes[0] != kSpecVersion && bytes[0] != kSpecVersionHighG) return FrameResult::UnknownVersion;
    const uint32_t need = bytes[0] == kSpecVersion ? kHeaderBodyBytes : kHeaderV2BodyBytes;
    if (len != need) return FrameResult::BadLength;
    s_.read(body, bytes, need);
    headerBodyParse(bytes, &header_);
    if (header_.hasHighG()) highGBlockParse(bytes + kHeaderBodyBytes, &header_.highg);
    if (headerCheck(header_) != FrameResult::Ok) return FrameResult::BadField;
    have_header_ = true;
    traj_expected_ = trajectoryCount(header_);
    raw_sample_bytes_ = rawSampleBytes(header_);
    visitor_.onHeader(header_);
    return FrameResult::Ok;
  }

  FrameResult samples(uint32_t body, uint32_t len, bool trajectory) {
    if (len < kSampleFramePrefixBytes) return FrameResult::BadLength;
    uint8_t prefix[kSampleFramePrefixBytes];
    s_.read(body, prefix, kSampleFramePrefixBytes);
    const uint32_t first_index = readU32(prefix);
    const uint32_t count = prefix[4];
    const uint32_t per = trajectory ? header_.traj_per_frame : header_.raw_per_frame;
    const uint32_t sample_bytes = trajectory ? kTrajectorySampleBytes : raw_sample_bytes_;
    uint32_t& so_far = trajectory ? traj_received_ : raw_received_;
    const uint32_t expected = trajectory ? traj_expected_ : header_.sample_count;
    if (count == 0 || count > per) return FrameResult::BadField;
    if (len != kSampleFramePrefixBytes + count * sample_bytes) return FrameResult::BadLength;
    if (first_index != so_far) return FrameResult::SampleIndexMismatch;
    if (uint64_t{so_far} + count > expected) return FrameResult::CountMismatch;
    if (trajectory) in_trajectory_ = true;

    uint8_t b[kRawSampleBytesWithMag];
    uint32_t p = body + kSampleFramePrefixBytes;
    for (uint32_t i = 0; i < count; ++i, p += sample_bytes) {
      s_.read(p, b, sample_bytes);
      if (trajectory) {
        TrajectorySample t;
        for (int k = 0; k < 3; ++k) t.position_mm[k] = readI16(b + 2 * k);
        for (int k = 0; k < 3; ++k) t.velocity_mmps[k] = readI16(b + 6 + 2 * k);
        t.speed_mmps = readU16(b + 12);
        visitor_.onTrajectorySample(so_far + i, t);
      } else {
        RawSample r;
        r.dt_us = readU16(b);
        for (int k = 0; k < 3; ++k) r.accel[k] = readI16(b + 2 + 2 * k);
        for (int k = 0; k < 3; ++k) r.gyro[k] = readI16(b + 8 + 2 * k);
        for (int k = 0; k < 3; ++k) r.mag[k] = header_.hasMag() ? readI16(b + 14 + 2 * k) : int16_t{0};
        visitor_.onRawSample(so_far + i, r);
      }
    }
    so_far += count;
    return FrameResult::Ok;
  }

  FrameResult highg(uint32_t body, uint32_t len) {
    if (len < kHighGPrefixBytes) return FrameResult::BadLength;
    uint8_t prefix[kHighGPrefixBytes];
    s_.read(body, prefix, kHighGPrefixBytes);
    const uint32_t first_index = readU32(prefix);
    const uint32_t count = prefix[4];
    if (count == 0 || count > header_.highg.per_frame) return FrameResult::BadField;
    if (len != kHighGPrefixBytes + count * kHighGSampleBytes) return FrameResult::BadLength;
    if (first_index != highg_received_) return FrameResult::SampleIndexMismatch;
    if (uint64_t{highg_received_} + count > header_.highg.sample_count) return FrameResult::CountMismatch;
    in_highg_ = true;
    visitor_.onHighGFrame(highg_frames_++, readI32(prefix + 5));
    uint8_t b[kHighGSampleBytes];
    uint32_t p = body + kHighGPrefixBytes;
    for (uint32_t i = 0; i < count; ++i, p += kHighGSampleBytes) {
      s_.read(p, b, kHighGSampleBytes);
      HighGSample g;
      for (int k = 0; k < 3; ++k) g.accel[k] = readI16(b + 2 * k);
      visitor_.onHighGSample(highg_received_ + i, g);
    }
    highg_received_ += count;
    return FrameResult::Ok;
  }

  FrameResult signature(uint32_t p, uint32_t body, uint32_t len) {
    uint8_t b[kSignatureBodyBytes] = {};
    if (len == kSignatureBodyBytes) s_.read(body, b, kSignatureBodyBytes);
    Signature sig;
    const FrameResult r = signatureBodyParse(b, len, &sig);
    if (r != FrameResult::Ok) return r;
    signed_seen_ = true;
    visitor_.onSignature(sig, s_, p);
    return FrameResult::Ok;
  }

  FrameResult end(uint32_t p, uint32_t len) {
    if (len != kEndBodyBytes) return FrameResult::BadLength;
    uint8_t b[kEndBodyBytes];
    s_.read(p + kFrameHeaderBytes, b, kEndBodyBytes);
    end_.raw_count = readU32(b);
    end_.traj_count = readU32(b + 4);
    end_.crc32 = readU32(b + 8);
    if (s_.crcOfPrefix(p + kFrameHeaderBytes + 8) != end_.crc32) return FrameResult::CrcMismatch;
    if (end_.raw_count != header_.sample_count || end_.raw_count != raw_received_ ||
        end_.traj_count != traj_expected_ || end_.traj_count != traj_received_) {
      return FrameResult::CountMismatch;
    }
    if (header_.hasHighG() && highg_received_ != header_.highg.sample_count) return FrameResult::CountMismatch;
    return FrameResult::Ok;
  }

  const Stream& s_;
  uint32_t log_len_;
  SessionVisitor& visitor_;
  SessionHeader header_{};
  SessionEnd end_{};
  bool have_header_ = false;
  bool in_trajectory_ = false;
  bool in_highg_ = false;
  bool signed_seen_ = false;
  uint32_t highg_received_ = 0;
  uint32_t highg_frames_ = 0;
  uint32_t raw_sample_bytes_ = kRawSampleBytes;
  uint32_t raw_received_ = 0;
  uint32_t traj_received_ = 0;
  uint32_t traj_expected_ = 0;
};

}  // namespace

LogDecoder::LogDecoder(uint32_t* seq_slots, uint32_t slot_count) : slots_(seq_slots), slot_count_(slot_count) {
  for (uint32_t i = 0; i < slot_count_; ++i) slots_[i] = kNoRecord;
}

LogDecodeResult LogDecoder::decode(const uint8_t* log, size_t log_size, SessionVisitor& visitor) {
  for (uint32_t i = 0; i < dirty_; ++i) slots_[i] = kNoRecord;
  dirty_ = 0;
  const uint32_t len = static_cast<uint32_t>(log_size);

  // Step 1.
  if (len == 0) return fail(FrameResult::EmptyLog, 0);

  // Step 2: records front to back; slots_[seq] = the record's offset.
  uint32_t records = 0;
  for (uint32_t o = 0; o < len;) {
    if (len - o < 2) return fail(FrameResult::Truncated, o);
    const uint32_t l = readU16(log + o);
    if (l < kRecordLengthMin || l > kRecordLengthMax) return fail(FrameResult::BadLength, o);
    if (l + 2 > len - o) return fail(FrameResult::Truncated, o);
    const uint32_t seq = readU16(log + o + 2);
    if (seq >= slot_count_) return fail(FrameResult::CapacityExceeded, o);
    if (slots_[seq] != kNoRecord) return fail(FrameResult::DuplicateSequence, o);
    slots_[seq] = o;
    if (seq + 1 > dirty_) dirty_ = seq + 1;
    ++records;
    o += 2 + l;
  }
  const uint32_t highest = dirty_ - 1;

  // Step 3: with no gap the seqs are exactly 0..highest.
  if (records != highest + 1) {
    uint32_t m = 0;
    while (slots_[m] != kNoRecord) ++m;
    uint32_t above = m + 1;
    while (slots_[above] == kNoRecord) ++above;  // ends at `highest` at the latest
    return fail(FrameResult::SequenceGap, slots_[above]);
  }

  // Step 4, in seq order.
  const uint32_t chunk_bytes = readU16(log + slots_[0]) - kSeqBytes;
  uint32_t stream_len = 0;
  for (uint32_t seq = 0; seq <= highest; ++seq) {
    const uint32_t chunk = readU16(log + slots_[seq]) - kSeqBytes;
    if (seq < highest ? chunk != chunk_bytes : chunk > chunk_bytes) return fail(FrameResult::BadLength, slots_[seq]);
    stream_len += chunk;
  }

  // Step 5.
  const Stream stream(log, slots_, chunk_bytes, stream_len);
  FrameReader reader(stream, len, visitor);
  const FrameError e = reader.run();
  if (!e.ok()) return LogDecodeResult{e, 0, 0};
  return LogDecodeResult{frameOk(), chunk_bytes, records};
}

}  // namespace frame_spec
}  // namespace moladis

#include "moladis/frame_spec/session_encoder.h"

#include <string.h>

#include "moladis/frame_spec/byte_order.h"

namespace moladis {
namespace frame_spec {
namespace {

constexpr uint32_t kSampleFrameOverhead = kFrameHeaderBytes + kSampleFramePrefixBytes;
constexpr uint32_t kEndFrameBytes = kFrameHeaderBytes + kEndBodyBytes;
constexpr uint32_t kMaxDtUs = 0xFFFF;

size_t minSize(size_t a, size_t b) { return a < b ? a : b; }

}  // namespace

SessionEncoder::SessionEncoder(const SessionHeader& header, const SampleSource& source, uint8_t chunk_bytes)
    : header_(header), source_(source), layout_(sessionLayout(header)), chunk_bytes_(chunk_bytes) {
  header_frame_[0] = static_cast<uint8_t>(FrameType::SessionHeader);
  writeU16(header_frame_ + 1, static_cast<uint16_t>(header_.bodyBytes()));
  headerBodyEncode(header_, header_frame_ + kFrameHeaderBytes);
  if (header_.hasHighG()) highGBlockEncode(header_.highg, header_frame_ + kFrameHeaderBytes + kHeaderBodyBytes);
  // Clipped only for absurd headers, which begin() refuses (too many notifications).
  stream_bytes_ = layout_.stream_bytes > 0xFFFFFFFFu ? 0xFFFFFFFFu : static_cast<uint32_t>(layout_.stream_bytes);
}

FrameError SessionEncoder::begin(uint32_t known_crc32) {
  const FrameError e = checkShape();
  if (!e.ok()) return e;
  crc_ = known_crc32;
  ready_ = true;
  return frameOk();
}

FrameError SessionEncoder::checkShape() {
  ready_ = false;
  // Refusals are all value_out_of_range, the one encoder code of SPEC 11.
  if ((header_.spec_version != kSpecVersion && header_.spec_version != kSpecVersionHighG) ||
      headerCheck(header_) != FrameResult::Ok) {
    return frameError(FrameResult::ValueOutOfRange, 0);
  }
  if (chunk_bytes_ == 0 || chunk_bytes_ > kChunkBytesMax) return frameError(FrameResult::ValueOutOfRange, 0);
  if (header_.isSigned() && (signature_ == nullptr || signature_->key_id == 0)) {
    return frameError(FrameResult::ValueOutOfRange, 0);  // SPEC 13: a signed header needs its Signature
  }
  const uint64_t notifications = (layout_.stream_bytes + chunk_bytes_ - 1) / chunk_bytes_;
  if (notifications > kMaxNotifications) return frameError(FrameResult::ValueOutOfRange, 0);
  notification_count_ = static_cast<uint32_t>(notifications);
  return frameOk();
}

FrameError SessionEncoder::begin() {
  const FrameError shape = checkShape();
  if (!shape.ok()) return shape;
  for (uint32_t i = 0; i < layout_.raw_count; ++i) {
    RawSample s;
    if (!source_.rawSample(i, &s)) return frameError(FrameResult::BadField, i);
    if (s.dt_us > kMaxDtUs) return frameError(FrameResult::ValueOutOfRange, i);
  }
  for (uint32_t i = 0; i < layout_.traj_count; ++i) {
    TrajectorySample s;
    if (!source_.trajectorySample(i, &s)) return frameError(FrameResult::BadField, i);
  }
  for (uint32_t i = 0; i < layout_.highg_count; ++i) {
    HighGSample s;
    if (!source_.highGSample(i, &s)) return frameError(FrameResult::BadField, i);
  }
  for (uint32_t f = 0; f < layout_.highg_frames; ++f) {
    int32_t t;
    if (!source_.highGFrameTime(f, &t)) return frameError(FrameResult::BadField, f);
  }

  // Hash everything before the crc32 field: the SessionEnd's type, len, raw_count, traj_count.
  Crc32 crc;
  const uint32_t hashed = static_cast<uint32_t>(layout_.end_start) + kFrameHeaderBytes + 8;
  uint8_t block[64];
  for (uint32_t pos = 0; pos < hashed;) {
    const size_t want = minSize(sizeof block, hashed - pos);
    if (readStream(pos, block, want) != want) return frameError(FrameResult::BadField, 0);
    crc.update(block, want);
    pos += static_cast<uint32_t>(want);
  }
  crc_ = crc.value();
  ready_ = true;
  return frameOk();
}

size_t SessionEncoder::notification(uint32_t seq, uint8_t* out, size_t capacity) const {
  if (!ready_ || seq >= notification_count_) return 0;
  const uint32_t start = seq * chunk_bytes_;
  const size_t len = minSize(chunk_bytes_, stream_bytes_ - start);
  if (capacity < kSeqBytes + len) return 0;
  writeU16(out, static_cast<uint16_t>(seq));
  if (readStream(start, out + kSeqBytes, len) != len) return 0;
  return kSeqBytes + len;
}

size_t SessionEncoder::readStream(uint32_t pos, uint8_t* out, size_t len) const {
  size_t done = 0;
  while (done < len && pos < stream_bytes_) {
    size_t n;
    if (pos < layout_.raw_start) {
      n = minSize(len - done, static_cast<size_t>(layout_.raw_start - pos));
      memcpy(out + done, header_frame_ + pos, n);
    } else if (pos < layout_.highg_start) {
      n = readSampleSection(static_cast<uint32_t>(pos - layout_.raw_start), out + done, len - done, false);
    } else if (pos < layout_.traj_start) {
      n = readHighGSection(static_cast<uint32_t>(pos - layout_.highg_start), out + done, len - done);
    } else if (pos < layout_.signature_start) {
      n = readSampleSection(static_cast<uint32_t>(pos - layout_.traj_start), out + done, len - done, true);
    } else if (pos < layout_.end_start) {
      // SPEC 13.2; before setSignature() (a device computing the HMAC) nothing reads this far.
      if (signature_ == nullptr) return 0;
      uint8_t frame[kSignatureFrameBytes];
      frame[0] = kSignatureFrameType;
      writeU16(frame + 1, static_cast<uint16_t>(kSignatureBodyBytes));
      signatureBodyEncode(*signature_, frame + kFrameHeaderBytes);
      const uint32_t within = static_cast<uint32_t>(pos - layout_.signature_start);
      n = minSize(len - done, kSignatureFrameBytes - within);
      memcpy(out + done, frame + within, n);
    } else {
      uint8_t end[kEndFrameBytes];
      end[0] = static_cast<uint8_t>(FrameType::SessionEnd);
      writeU16(end + 1, static_cast<uint16_t>(kEndBodyBytes));
      writeU32(end + 3, layout_.raw_count);
      writeU32(end + 7, layout_.traj_count);
      writeU32(end + 11, crc_);
      const uint32_t within = static_cast<uint32_t>(pos - layout_.end_start);
      n = minSize(len - done, kEndFrameBytes - within);
      memcpy(out + done, end + within, n);
    }
    if (n == 0) return 0;
    done += n;
    pos += static_cast<uint32_t>(n);
  }
  return done;
}

// A section is a run of frames of `per` samples each (the last holds the rest), so the
// frame holding byte `rel` is rel / full_frame_bytes.
size_t SessionEncoder::readSampleSection(uint32_t rel, uint8_t* out, size_t len, bool trajectory) const {
  const uint32_t per = trajectory ? header_.traj_per_frame : header_.raw_per_frame;
  const uint32_t total = trajectory ? layout_.traj_count : layout_.raw_count;
  const uint32_t sample_bytes = trajectory ? kTrajectorySampleBytes : layout_.raw_sample_bytes;
  const uint32_t full_frame = kSampleFrameOverhead + per * sample_bytes;
  const uint32_t frame = rel / full_frame;
  const uint32_t within = rel % full_frame;
  const uint32_t first_index = frame * per;
  const uint32_t count = (total - first_index) < per ? (total - first_index) : per;

  if (within < kSampleFrameOverhead) {
    uint8_t prefix[kSampleFrameOverhead];
    prefix[0] = static_cast<uint8_t>(trajectory ? FrameType::Trajectory : FrameType::RawSamples);
    writeU16(prefix + 1, static_cast<uint16_t>(kSampleFramePrefixBytes + count * sample_bytes));
    writeU32(prefix + 3, first_index);
    prefix[7] = static_cast<uint8_t>(count);
    const size_t n = minSize(len, kSampleFrameOverhead - within);
    memcpy(out, prefix + within, n);
    return n;
  }
  const uint32_t sample = (within - kSampleFrameOverhead) / sample_bytes;
  const uint32_t offset = (within - kSampleFrameOverhead) % sample_bytes;
  uint8_t bytes[kRawSampleBytesWithMag];
  if (!sampleBytes(trajectory, first_index + sample, bytes)) return 0;
  const size_t n = minSize(len, sample_bytes - offset);
  memcpy(out, bytes + offset, n);
  return n;
}

// HighGSamples frames: 9-byte prefix (with the frame's t_first_us), then 6-byte samples.
size_t SessionEncoder::readHighGSection(uint32_t rel, uint8_t* out, size_t len) const {
  const uint32_t per = header_.highg.per_frame;
  const uint32_t total = layout_.highg_count;
  constexpr uint32_t kOverhead = kFrameHeaderBytes + kHighGPrefixBytes;
  const uint32_t full_frame = kOverhead + per * kHighGSampleBytes;
  const uint32_t frame = rel / full_frame;
  const uint32_t within = rel % full_frame;
  const uint32_t first_index = frame * per;
  const uint32_t count = (total - first_index) < per ? (total - first_index) : per;
  if (within < kOverhead) {
    uint8_t prefix[kOverhead];
    int32_t t_first_us = 0;
    if (!source_.highGFrameTime(frame, &t_first_us)) return 0;
    prefix[0] = static_cast<uint8_t>(FrameType::HighGSamples);
    writeU16(prefix + 1, static_cast<uint16_t>(kHighGPrefixBytes + count * kHighGSampleBytes));
    writeU32(prefix + 3, first_index);
    prefix[7] = static_cast<uint8_t>(count);
    writeI32(prefix + 8, t_first_us);
    const size_t n = minSize(len, kOverhead - within);
    memcpy(out, prefix + within, n);
    return n;
  }
  const uint32_t sample = (within - kOverhead) / kHighGSampleBytes;
  const uint32_t offset = (within - kOverhead) % kHighGSampleBytes;
  HighGSample s;
  if (!source_.highGSample(first_index + sample, &s)) return 0;
  uint8_t bytes[kHighGSampleBytes];
  for (int i = 0; i < 3; ++i) writeI16(bytes + 2 * i, s.accel[i]);
  const size_t n = minSize(len, kHighGSampleBytes - offset);
  memcpy(out, bytes + offset, n);
  return n;
}

bool SessionEncoder::sampleBytes(bool trajectory, uint32_t index, uint8_t* out) const {
  if (trajectory) {
    TrajectorySample s;
    if (!source_.trajectorySample(index, &s)) return false;
    for (int i = 0; i < 3; ++i) writeI16(out + 2 * i, s.position_mm[i]);
    for (int i = 0; i < 3; ++i) writeI16(out + 6 + 2 * i, s.velocity_mmps[i]);
    writeU16(out + 12, s.speed_mmps);
    return true;
  }
  RawSample s;
  if (!source_.rawSample(index, &s) || s.dt_us > kMaxDtUs) return false;
  writeU16(out, static_cast<uint16_t>(s.dt_us));
  for (int i = 0; i < 3; ++i) writeI16(out + 2 + 2 * i, s.accel[i]);
  for (int i = 0; i < 3; ++i) writeI16(out + 8 + 2 * i, s.gyro[i]);
  if (header_.hasMag()) {
    for (int i = 0; i < 3; ++i) writeI16(out + 14 + 2 * i, s.mag[i]);
  }
  return true;
}

}  // namespace frame_spec
}  // namespace moladis

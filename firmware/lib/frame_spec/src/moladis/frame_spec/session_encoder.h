// Streaming encoder for the device (SPEC section 9, canonical encoder): the stream is never
// held in RAM. Every frame has a size fixed by the header, so the frame holding any stream
// byte is found arithmetically and notification k is regenerated on demand for a RESEND,
// byte-identical to the first time.
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "moladis/frame_spec/crc32.h"
#include "moladis/frame_spec/frame_result.h"
#include "moladis/frame_spec/session.h"
#include "moladis/frame_spec/signature.h"

namespace moladis {
namespace frame_spec {

// Random access to one capture's samples, e.g. the device's int16 capture buffer.
// Indices are below the header's sample_count / trajectoryCount(header).
// Returning false means the sample is not available: the encoder fails with BadField.
class SampleSource {
 public:
  virtual bool rawSample(uint32_t index, RawSample* out) const = 0;
  virtual bool trajectorySample(uint32_t index, TrajectorySample* out) const = 0;
  // High-g add-on (spec_version 2 headers only): sample `index` below highg.sample_count, and
  // the time of HighGSamples frame `frame`'s first sample, microseconds after raw sample 0.
  virtual bool highGSample(uint32_t index, HighGSample* out) const {
    (void)index;
    (void)out;
    return false;
  }
  virtual bool highGFrameTime(uint32_t frame, int32_t* t_first_us) const {
    (void)frame;
    (void)t_first_us;
    return false;
  }

 protected:
  ~SampleSource() = default;
};

// Largest notification value: u16 seq + kChunkBytesMax.
constexpr size_t kNotificationBytesMax = kSeqBytes + kChunkBytesMax;

class SessionEncoder {
 public:
  // `header` is copied; `source` must outlive the encoder and not change while it is used
  // (a RESEND must see the same samples). Call begin() before anything else.
  SessionEncoder(const SessionHeader& header, const SampleSource& source, uint8_t chunk_bytes);

  // Checks header, samples and chunk size, and hashes the stream once (one pass over the
  // samples) so the SessionEnd can carry its CRC-32. Errors: ValueOutOfRange (spec_version
  // other than 1, a header the decoder would reject, dt_us above 65535, chunk_bytes outside
  // 1..242, more than 65536 notifications); BadField (the source cannot give a sample).
  // For sample errors the offset is the sample index, else 0.
  FrameError begin();

  // For a capture whose CRC is already known (from an earlier begin()): the same header and
  // chunk checks, but no pass over the samples, so opening a RESEND costs nothing. The
  // caller vouches that `known_crc32` is what begin() computed for these samples.
  FrameError begin(uint32_t known_crc32);

  // Signed captures (SPEC 13): a header with flags bit 1 needs the Signature it carries
  // before begin() (begin() refuses it otherwise, ValueOutOfRange); `signature` must outlive
  // the encoder. The bytes it covers, [0, signedBytes()), can be read before it is known.
  void setSignature(const Signature* signature) { signature_ = signature; }
  uint32_t signedBytes() const { return static_cast<uint32_t>(layout_.signature_start); }

  bool ready() const { return ready_; }
  uint32_t streamBytes() const { return stream_bytes_; }
  uint32_t notificationCount() const { return notification_count_; }
  uint8_t chunkBytes() const { return chunk_bytes_; }
  // CRC-32 the SessionEnd carries and an ACK must repeat.
  uint32_t crc32() const { return crc_; }
  const SessionHeader& header() const { return header_; }

  // Writes notification `seq` (u16 seq + chunk) into `out` and returns its length, or 0
  // when not ready, `seq` is past the last notification, `capacity` is too small for it,
  // or the source fails. Every notification is chunk_bytes + 2 bytes except the last.
  size_t notification(uint32_t seq, uint8_t* out, size_t capacity) const;

  // Copies stream bytes [pos, pos+len) into `out`; returns how many were copied (fewer at
  // the end of the stream, 0 on a source failure). Usable before begin() except that the
  // CRC field then reads as 0.
  size_t readStream(uint32_t pos, uint8_t* out, size_t len) const;

 private:
  FrameError checkShape();
  // Reads from a run of equal sample frames starting at stream position `start`.
  size_t readSampleSection(uint32_t rel, uint8_t* out, size_t len, bool trajectory) const;
  size_t readHighGSection(uint32_t rel, uint8_t* out, size_t len) const;
  bool sampleBytes(bool trajectory, uint32_t index, uint8_t* out) const;

  SessionHeader header_;
  const SampleSource& source_;
  SessionLayout layout_;
  uint8_t header_frame_[kFrameHeaderBytes + kHeaderV2BodyBytes];
  uint8_t chunk_bytes_;
  bool ready_ = false;
  uint32_t stream_bytes_ = 0;
  uint32_t notification_count_ = 0;
  uint32_t crc_ = 0;
  const Signature* signature_ = nullptr;
};

}  // namespace frame_spec
}  // namespace moladis

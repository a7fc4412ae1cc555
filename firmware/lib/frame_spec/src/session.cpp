#include "moladis/frame_spec/session.h"
#include "moladis/frame_spec/signature.h"

#include <string.h>

#include "moladis/frame_spec/byte_order.h"

namespace moladis {
namespace frame_spec {
namespace {

constexpr const char* kSensorNames[] = {"LSM9DS1", "BMI270_BMM150", "LSM6DSO32", "HIGH_G"};
constexpr const char* kHighGPartNames[] = {"ADXL375", "H3LIS331DL"};

void writeI16x(uint8_t* p, const int16_t* v, int n) {
  for (int i = 0; i < n; ++i) writeI16(p + 2 * i, v[i]);
}
void writeI32x(uint8_t* p, const int32_t* v, int n) {
  for (int i = 0; i < n; ++i) writeI32(p + 4 * i, v[i]);
}
void readI16x(const uint8_t* p, int16_t* v, int n) {
  for (int i = 0; i < n; ++i) v[i] = readI16(p + 2 * i);
}
void readI32x(const uint8_t* p, int32_t* v, int n) {
  for (int i = 0; i < n; ++i) v[i] = readI32(p + 4 * i);
}

uint64_t ceilDiv(uint64_t a, uint64_t b) { return (a + b - 1) / b; }

}  // namespace

const char* sensorModelName(uint8_t model) {
  return (model >= 1 && model <= 4) ? kSensorNames[model - 1] : nullptr;
}

uint8_t sensorModelFromName(const char* name) {
  for (uint8_t i = 0; i < 4; ++i) {
    if (strcmp(kSensorNames[i], name) == 0) return static_cast<uint8_t>(i + 1);
  }
  return 0;
}

const char* highGPartName(uint8_t part) { return (part >= 1 && part <= 2) ? kHighGPartNames[part - 1] : nullptr; }

uint8_t highGPartFromName(const char* name) {
  for (uint8_t i = 0; i < 2; ++i) {
    if (strcmp(kHighGPartNames[i], name) == 0) return static_cast<uint8_t>(i + 1);
  }
  return 0;
}

// Offsets relative to body offset 138 (SPEC 4.5, spec.json "highg_fields").
void highGBlockEncode(const HighGHeader& g, uint8_t out[kHighGBlockBytes]) {
  out[0] = g.part;
  out[1] = g.per_frame;
  writeU16(out + 2, g.range_g);
  writeU32(out + 4, g.scale_ng);
  writeU32(out + 8, g.odr_mhz);
  writeU32(out + 12, g.sample_count);
  writeI32x(out + 16, g.rotation_ppm, 9);
}

void highGBlockParse(const uint8_t in[kHighGBlockBytes], HighGHeader* g) {
  g->part = in[0];
  g->per_frame = in[1];
  g->range_g = readU16(in + 2);
  g->scale_ng = readU32(in + 4);
  g->odr_mhz = readU32(in + 8);
  g->sample_count = readU32(in + 12);
  readI32x(in + 16, g->rotation_ppm, 9);
}

// Offsets are those of SPEC 4.1 (spec.json "session_header").
void headerBodyEncode(const SessionHeader& h, uint8_t out[kHeaderBodyBytes]) {
  out[0] = h.spec_version;
  out[1] = h.sensor_model;
  memcpy(out + 2, h.device_id, 6);
  memcpy(out + 8, h.firmware, 3);
  out[11] = h.flags;
  writeU16(out + 12, h.capture_id);
  writeU32(out + 14, h.sample_count);
  writeU32(out + 18, h.odr_mhz);
  writeU16(out + 22, h.accel_range_g);
  writeU16(out + 24, h.gyro_range_dps);
  writeU16(out + 26, h.mag_range_uT);
  writeU32(out + 28, h.accel_scale_ng);
  writeU32(out + 32, h.gyro_scale_udps);
  writeU32(out + 36, h.mag_scale_pT);
  writeU64(out + 40, h.start_unix_ms);
  writeU32(out + 48, h.start_uptime_ms);
  out[52] = h.raw_per_frame;
  out[53] = h.traj_per_frame;
  out[54] = h.traj_stride;
  out[55] = h.reserved;
  const Calibration& c = h.calibration;
  writeU32(out + 56, c.id);
  writeI16x(out + 60, c.accel_bias, 3);
  writeI32x(out + 66, c.accel_gain_ppm, 3);
  writeI16x(out + 78, c.gyro_bias, 3);
  writeI32x(out + 84, c.gyro_gain_ppm, 3);
  writeI16x(out + 96, c.mag_hard_iron, 3);
  writeI32x(out + 102, c.mag_soft_iron_ppm, 9);
}

void headerBodyParse(const uint8_t in[kHeaderBodyBytes], SessionHeader* h) {
  h->spec_version = in[0];
  h->sensor_model = in[1];
  memcpy(h->device_id, in + 2, 6);
  memcpy(h->firmware, in + 8, 3);
  h->flags = in[11];
  h->capture_id = readU16(in + 12);
  h->sample_count = readU32(in + 14);
  h->odr_mhz = readU32(in + 18);
  h->accel_range_g = readU16(in + 22);
  h->gyro_range_dps = readU16(in + 24);
  h->mag_range_uT = readU16(in + 26);
  h->accel_scale_ng = readU32(in + 28);
  h->gyro_scale_udps = readU32(in + 32);
  h->mag_scale_pT = readU32(in + 36);
  h->start_unix_ms = readU64(in + 40);
  h->start_uptime_ms = readU32(in + 48);
  h->raw_per_frame = in[52];
  h->traj_per_frame = in[53];
  h->traj_stride = in[54];
  h->reserved = in[55];
  Calibration& c = h->calibration;
  c.id = readU32(in + 56);
  readI16x(in + 60, c.accel_bias, 3);
  readI32x(in + 66, c.accel_gain_ppm, 3);
  readI16x(in + 78, c.gyro_bias, 3);
  readI32x(in + 84, c.gyro_gain_ppm, 3);
  readI16x(in + 96, c.mag_hard_iron, 3);
  readI32x(in + 102, c.mag_soft_iron_ppm, 9);
}

FrameResult headerCheck(const SessionHeader& h) {
  if (sensorModelName(h.sensor_model) == nullptr) return FrameResult::BadField;
  if ((h.flags & ~(kFlagHasMag | kFlagSigned | kFlagEndAnchored)) != 0) return FrameResult::BadField;
  if (h.sample_count == 0 || h.odr_mhz == 0) return FrameResult::BadField;
  if (h.raw_per_frame == 0 || h.traj_per_frame == 0) return FrameResult::BadField;
  if (h.reserved != 0) return FrameResult::BadField;
  if (h.hasHighG()) {
    const HighGHeader& g = h.highg;
    if (highGPartName(g.part) == nullptr || g.per_frame == 0 || g.odr_mhz == 0 || g.sample_count == 0) {
      return FrameResult::BadField;
    }
  }
  return FrameResult::Ok;
}

uint32_t trajectoryCount(const SessionHeader& h) {
  return h.traj_stride == 0 ? 0 : static_cast<uint32_t>(ceilDiv(h.sample_count, h.traj_stride));
}

uint32_t rawSampleBytes(const SessionHeader& h) {
  return h.hasMag() ? kRawSampleBytesWithMag : kRawSampleBytes;
}

SessionLayout sessionLayout(const SessionHeader& h) {
  SessionLayout l{};
  const uint32_t prefix = kFrameHeaderBytes + kSampleFramePrefixBytes;
  l.raw_sample_bytes = rawSampleBytes(h);
  l.raw_count = h.sample_count;
  l.raw_frames = h.raw_per_frame ? static_cast<uint32_t>(ceilDiv(l.raw_count, h.raw_per_frame)) : 0;
  l.traj_count = trajectoryCount(h);
  l.traj_frames = h.traj_per_frame ? static_cast<uint32_t>(ceilDiv(l.traj_count, h.traj_per_frame)) : 0;
  if (h.hasHighG()) {
    l.highg_count = h.highg.sample_count;
    l.highg_frames = h.highg.per_frame ? static_cast<uint32_t>(ceilDiv(l.highg_count, h.highg.per_frame)) : 0;
  }
  l.raw_start = kFrameHeaderBytes + h.bodyBytes();
  l.highg_start = l.raw_start + uint64_t{l.raw_frames} * prefix + uint64_t{l.raw_count} * l.raw_sample_bytes;
  l.traj_start = l.highg_start + uint64_t{l.highg_frames} * (kFrameHeaderBytes + kHighGPrefixBytes) +
                 uint64_t{l.highg_count} * kHighGSampleBytes;
  l.signature_start = l.traj_start + uint64_t{l.traj_frames} * prefix + uint64_t{l.traj_count} * kTrajectorySampleBytes;
  l.end_start = l.signature_start + (h.isSigned() ? kSignatureFrameBytes : 0);
  l.stream_bytes = l.end_start + kFrameHeaderBytes + kEndBodyBytes;
  return l;
}

}  // namespace frame_spec
}  // namespace moladis

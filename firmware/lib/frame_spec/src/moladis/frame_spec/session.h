// The session stream of SPEC section 4: frame types, the header and sample structs, and
// the fixed layout that lets an encoder find any stream byte arithmetically.
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "moladis/frame_spec/frame_result.h"
#include "moladis/frame_spec/signature.h"
#include "moladis/frame_spec/spec_constants.h"

namespace moladis {
namespace frame_spec {

constexpr uint8_t kSpecVersion = spec::kSpecVersion;
// A header naming the high-g add-on (SPEC 4.5); written only when the add-on is present, so a
// v1 decoder refuses exactly those captures (unknown_version).
constexpr uint8_t kSpecVersionHighG = spec::kSpecVersionHighG;

enum class FrameType : uint8_t {
  SessionHeader = spec::kFrameTypeSessionHeader,
  RawSamples = spec::kFrameTypeRawSamples,
  Trajectory = spec::kFrameTypeTrajectory,
  SessionEnd = spec::kFrameTypeSessionEnd,
  HighGSamples = spec::kFrameTypeHighgSamples,  // only in a spec_version 2 session
  Signature = spec::kFrameTypeSignature,        // signed captures (SPEC 13), any version; signature.h
};

constexpr uint32_t kFrameHeaderBytes = spec::kFrameHeaderBytes;  // u8 type + u16 len
constexpr uint32_t kHeaderBodyBytes = spec::kHeaderBodyBytes;
constexpr uint32_t kHighGBlockBytes = 52;          // after the v1 body in a spec_version 2 header
constexpr uint32_t kHeaderV2BodyBytes = kHeaderBodyBytes + kHighGBlockBytes;  // 190
static_assert(kHeaderV2BodyBytes == spec::kHeaderV2BodyBytes, "the high-g block is 52 bytes (SPEC 4.5)");
constexpr uint32_t kHighGPrefixBytes = spec::kHighgPrefixBytes;      // u32 first_index + u8 count + i32 t_first_us
constexpr uint32_t kHighGSampleBytes = spec::kHighgSampleBytes;      // i16 hx, hy, hz
constexpr uint32_t kSampleFramePrefixBytes = spec::kRawPrefixBytes;  // u32 first_index + u8 count
constexpr uint32_t kRawSampleBytes = spec::kRawSampleBytes;
constexpr uint32_t kRawSampleBytesWithMag = spec::kRawSampleBytesWithMag;
constexpr uint32_t kTrajectorySampleBytes = spec::kTrajectorySampleBytes;
constexpr uint32_t kEndBodyBytes = spec::kEndBodyBytes;
constexpr uint8_t kFlagHasMag = spec::kFlagHasMag;
// The samples are in measured (forward) time order, but the reconstruction anchors at the still
// that closes the window and runs backwards (a detected window with no still before the wind-up).
constexpr uint8_t kFlagEndAnchored = spec::kFlagEndAnchored;

// Transport (SPEC section 3 and 5).
constexpr uint32_t kSeqBytes = 2;
constexpr uint32_t kRecordLengthMin = spec::kRecordLengthMin;  // seq + at least one stream byte
constexpr uint32_t kRecordLengthMax = spec::kRecordLengthMax;  // MTU 247 - 3
constexpr uint32_t kChunkBytesMax = kRecordLengthMax - kSeqBytes;  // 242
constexpr uint32_t kMaxNotifications = 65536;      // u16 seq

// chunk_bytes for a negotiated ATT MTU: min(MTU, 247) - 3 - 2; an MTU below the ATT
// minimum of 23 is treated as 23.
constexpr uint8_t chunkBytesForMtu(uint16_t mtu) {
  return static_cast<uint8_t>((mtu < 23 ? 23 : (mtu > 247 ? 247 : mtu)) - 3 - 2);
}

enum class SensorModel : uint8_t {
  Lsm9ds1 = spec::kSensorModelLSM9DS1, Bmi270Bmm150 = spec::kSensorModelBMI270BMM150,
  Lsm6dso32 = spec::kSensorModelLSM6DSO32, HighG = spec::kSensorModelHIGHG,
};

// "LSM9DS1", ...; nullptr for a model number the spec does not define.
const char* sensorModelName(uint8_t model);
// Inverse of sensorModelName; 0 when unknown.
uint8_t sensorModelFromName(const char* name);

enum class HighGPart : uint8_t { Adxl375 = spec::kHighGPartADXL375, H3lis331dl = spec::kHighGPartH3LIS331DL };

// "ADXL375", "H3LIS331DL"; nullptr when unknown.
const char* highGPartName(uint8_t part);
uint8_t highGPartFromName(const char* name);

// The second accelerometer (SPEC 4.5), meaningful when spec_version is kSpecVersionHighG.
struct HighGHeader {
  uint8_t part;                   // HighGPart
  uint8_t per_frame;              // samples per HighGSamples frame, >= 1
  uint16_t range_g;
  uint32_t scale_ng;              // nano-g per LSB
  uint32_t odr_mhz;               // > 0
  uint32_t sample_count;          // >= 1
  int32_t rotation_ppm[9];        // row-major, 1e-6: v_imu = R v_highg
};

struct HighGSample {
  int16_t accel[3];               // the add-on's counts, its own axes
};

struct Calibration {
  uint32_t id;                    // 0 = none
  int16_t accel_bias[3];          // counts, subtracted before scaling
  int32_t accel_gain_ppm[3];      // gain = 1 + ppm/1e6
  int16_t gyro_bias[3];           // counts
  int32_t gyro_gain_ppm[3];
  int16_t mag_hard_iron[3];       // counts
  int32_t mag_soft_iron_ppm[9];   // row-major 3x3, identity = 1000000 on the diagonal
};

// Field names are the spec's, so this struct reads beside the table of SPEC 4.1.
struct SessionHeader {
  uint8_t spec_version;           // kSpecVersion
  uint8_t sensor_model;           // SensorModel
  uint8_t device_id[6];           // BLE address, transmitted byte order
  uint8_t firmware[3];            // major, minor, patch
  uint8_t flags;                  // kFlagHasMag
  uint16_t capture_id;
  uint32_t sample_count;          // raw samples, >= 1
  uint32_t odr_mhz;               // milli-hertz, > 0
  uint16_t accel_range_g;
  uint16_t gyro_range_dps;
  uint16_t mag_range_uT;
  uint32_t accel_scale_ng;        // nano-g per LSB
  uint32_t gyro_scale_udps;       // micro-deg/s per LSB
  uint32_t mag_scale_pT;          // pico-tesla per LSB
  uint64_t start_unix_ms;         // 0 = unknown
  uint32_t start_uptime_ms;
  uint8_t raw_per_frame;          // >= 1
  uint8_t traj_per_frame;         // >= 1
  uint8_t traj_stride;            // 0 = no trajectory
  uint8_t reserved;               // 0
  Calibration calibration;
  HighGHeader highg;              // only on the wire when spec_version is 2

  bool hasMag() const { return (flags & kFlagHasMag) != 0; }
  bool hasHighG() const { return spec_version == kSpecVersionHighG; }
  bool isSigned() const { return (flags & kFlagSigned) != 0; }  // SPEC 13
  bool isEndAnchored() const { return (flags & kFlagEndAnchored) != 0; }  // SPEC 4.1
  uint32_t bodyBytes() const { return hasHighG() ? kHeaderV2BodyBytes : kHeaderBodyBytes; }
};

struct RawSample {
  // Wider than the wire's u16 so an encoder can refuse a step above 65535 us instead of
  // silently wrapping it (value_out_of_range).
  uint32_t dt_us;                 // since the previous sample; 0 for sample 0
  int16_t accel[3];               // sensor counts, sensor frame
  int16_t gyro[3];
  int16_t mag[3];                 // only on the wire when the header has kFlagHasMag
};

struct TrajectorySample {
  int16_t position_mm[3];
  int16_t velocity_mmps[3];
  uint16_t speed_mmps;
};

struct SessionEnd {
  uint32_t raw_count;
  uint32_t traj_count;
  uint32_t crc32;
};

// Header body (138 bytes, v1 layout) to and from its struct. Parsing checks nothing; see headerCheck.
void headerBodyEncode(const SessionHeader& header, uint8_t out[kHeaderBodyBytes]);
void headerBodyParse(const uint8_t in[kHeaderBodyBytes], SessionHeader* header);
// The 52 bytes at offset 138 of a spec_version 2 body.
void highGBlockEncode(const HighGHeader& highg, uint8_t out[kHighGBlockBytes]);
void highGBlockParse(const uint8_t in[kHighGBlockBytes], HighGHeader* highg);

// The bad_field checks of SPEC 5.1 step 5.5 (everything but version and length):
// Ok or BadField.
FrameResult headerCheck(const SessionHeader& header);

// Trajectory samples a header implies: ceil(sample_count / traj_stride), 0 without trajectory.
uint32_t trajectoryCount(const SessionHeader& header);

uint32_t rawSampleBytes(const SessionHeader& header);

// Where every frame of a canonical stream (SPEC section 9) lies. Positions are u64 so a
// header with an absurd sample_count cannot overflow; encoders refuse such streams anyway.
struct SessionLayout {
  uint32_t raw_sample_bytes;      // 14 or 20
  uint32_t raw_count;
  uint32_t raw_frames;
  uint32_t traj_count;
  uint32_t traj_frames;
  uint32_t highg_count;           // 0 without the add-on
  uint32_t highg_frames;
  uint64_t raw_start;             // first RawSamples type byte
  uint64_t highg_start;           // first HighGSamples type byte (== traj_start without the add-on)
  uint64_t traj_start;            // first Trajectory type byte (== end_start without trajectory)
  uint64_t signature_start;       // Signature type byte (== end_start when not signed, SPEC 13)
  uint64_t end_start;             // SessionEnd type byte
  uint64_t stream_bytes;          // total, SessionEnd included
};

// Meaningful only for a header that passes headerCheck (per-frame counts >= 1).
SessionLayout sessionLayout(const SessionHeader& header);

}  // namespace frame_spec
}  // namespace moladis

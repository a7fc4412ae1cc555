// Helpers for the core tests: synthetic captures, and capture logs decoded with the device
// codec's LogDecoder (so a test checks what a browser would reassemble).
#pragma once

#include <math.h>
#include <stdint.h>

#include <memory>
#include <string>
#include <vector>

#include "device_rig.h"
#include "moladis/core/sensor.h"
#include "moladis/frame_spec/log_decoder.h"

namespace moladis {
namespace testing {

using Bytes = std::vector<uint8_t>;

// A still second, a second turning about z at `rate_dps` with the hand 0.8 m out, a still
// second: enough for the state machine and the pipeline to have something to chew on.
inline std::vector<core::ImuReading> syntheticThrow(const core::SensorConfig& sensor,
                                                    uint32_t samples = core::kCaptureSamples,
                                                    float rate_dps = 360.0f) {
  std::vector<core::ImuReading> out;
  const double g_per_count = sensor.accel_scale_ng * 1e-9;
  const double dps_per_count = sensor.gyro_scale_udps * 1e-6;
  const double period_us = 1e6 / (sensor.odr_mhz / 1000.0);
  for (uint32_t i = 0; i < samples; ++i) {
    const double t = i * period_us * 1e-6;
    core::ImuReading r = {};
    r.timestamp_us = static_cast<uint32_t>(llround(i * period_us));
    double w = 0.0;
    if (t > 1.0 && t < 2.0) w = rate_dps * sin(M_PI * (t - 1.0));  // smooth on and off
    const double w_rps = w * M_PI / 180.0;
    const double centripetal_g = w_rps * w_rps * 0.8 / 9.80665;
    r.accel[0] = static_cast<int16_t>(lround(-centripetal_g / g_per_count));
    r.accel[1] = 0;
    r.accel[2] = static_cast<int16_t>(lround(1.0 / g_per_count));
    r.gyro[2] = static_cast<int16_t>(lround(w / dps_per_count));
    r.mag[0] = 1500;
    r.mag[2] = -2500;
    out.push_back(r);
  }
  return out;
}

struct Decoded : frame_spec::SessionVisitor {
  void onHeader(const frame_spec::SessionHeader& h) override { header = h; }
  void onRawSample(uint32_t, const frame_spec::RawSample& s) override { raw.push_back(s); }
  void onTrajectorySample(uint32_t, const frame_spec::TrajectorySample& s) override {
    traj.push_back(s);
  }
  void onHighGFrame(uint32_t, int32_t t_first_us) override { highg_t_us.push_back(t_first_us); }
  void onHighGSample(uint32_t, const frame_spec::HighGSample& s) override { highg.push_back(s); }
  void onEnd(const frame_spec::SessionEnd& e) override { end = e; }

  frame_spec::LogDecodeResult result{};
  frame_spec::SessionHeader header{};
  std::vector<frame_spec::RawSample> raw;
  std::vector<frame_spec::TrajectorySample> traj;
  std::vector<frame_spec::HighGSample> highg;
  std::vector<int32_t> highg_t_us;
  frame_spec::SessionEnd end{};
};

inline void appendRecord(Bytes* log, const Bytes& n) {
  log->push_back(static_cast<uint8_t>(n.size()));
  log->push_back(static_cast<uint8_t>(n.size() >> 8));
  log->insert(log->end(), n.begin(), n.end());
}

inline Bytes logOf(const std::vector<Bytes>& notifications) {
  Bytes log;
  for (const Bytes& n : notifications) appendRecord(&log, n);
  return log;
}

inline std::unique_ptr<Decoded> decodeLog(const Bytes& log) {
  static std::vector<uint32_t> slots(frame_spec::kSeqSlotsFull);
  frame_spec::LogDecoder decoder(slots.data(), static_cast<uint32_t>(slots.size()));
  std::unique_ptr<Decoded> d(new Decoded());
  d->result = decoder.decode(log.data(), log.size(), *d);
  return d;
}

inline uint16_t seqOf(const Bytes& n) { return static_cast<uint16_t>(n[0] | (n[1] << 8)); }

inline std::string errorName(const frame_spec::LogDecodeResult& r) {
  return std::string(frame_spec::frameResultName(r.error.result)) + " at " +
         std::to_string(r.error.offset);
}

}  // namespace testing
}  // namespace moladis

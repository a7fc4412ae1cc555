// Linked by cross_build.sh for the Cortex-M4F: a device-style use of the library (encode a
// 6 s capture, send every notification, parse a command, write the status) that must link
// with newlib-nano and no heap. SessionEncoder's own RAM is its sizeof (stack or static).
#include "moladis/frame_spec/frame_spec.h"

using namespace moladis::frame_spec;

namespace {

struct Counts final : SampleSource {
  bool rawSample(uint32_t i, RawSample* out) const override {
    *out = RawSample{i ? 2100u : 0u, {1, 2, 3}, {4, 5, 6}, {0, 0, 0}};
    return true;
  }
  bool trajectorySample(uint32_t, TrajectorySample* out) const override {
    *out = TrajectorySample{};
    return true;
  }
};

Counts source;
volatile uint32_t sink;

}  // namespace

// The Arduino core provides this; bare newlib does not.
extern "C" void __cxa_pure_virtual() {
  for (;;) {
  }
}

int main() {
  SessionHeader h{};
  h.spec_version = kSpecVersion;
  h.sensor_model = static_cast<uint8_t>(SensorModel::Lsm9ds1);
  h.sample_count = 2856;
  h.odr_mhz = 476000;
  h.raw_per_frame = 17;
  h.traj_per_frame = 17;
  h.traj_stride = 4;
  SessionEncoder encoder(h, source, chunkBytesForMtu(247));
  if (!encoder.begin().ok()) return 1;
  uint8_t value[kNotificationBytesMax];
  for (uint32_t k = 0; k < encoder.notificationCount(); ++k) sink = sink + encoder.notification(k, value, sizeof value);
  const uint8_t ack[] = {0x04, 1, 0, 1, 2, 3, 4};
  ControlCommand command;
  sink = commandDecode(ack, sizeof ack, &command).ok();
  DeviceStatus status{};
  uint8_t bytes[kStatusBytes];
  statusEncode(status, bytes);
  sink = bytes[0];
  // 496 B since spec_version 2: the header (with its high-g block) and the 193-byte header frame.
  static_assert(sizeof(SessionEncoder) <= 512, "SessionEncoder grew; check the device RAM budget");
  return 0;
}

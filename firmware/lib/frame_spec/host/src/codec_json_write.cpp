// Canonical JSON writing of sessions, legacy logs, status and control commands (split out of
// codec.cpp unchanged).
#include "moladis/frame_spec/host/codec.h"
#include "moladis/frame_spec/host/signature.h"

#include <string.h>

#include <limits>
#include <memory>
#include <type_traits>

namespace moladis {
namespace frame_spec {
namespace host {
namespace {

// ---- canonical JSON writing -----------------------------------------------------------

template <typename T>
void appendArray(std::string* out, const T* v, int n) {
  out->push_back('[');
  for (int i = 0; i < n; ++i) {
    if (i) out->push_back(',');
    appendInt(out, v[i]);
  }
  out->push_back(']');
}

void appendKey(std::string* out, const char* key) {
  out->push_back('"');
  out->append(key);
  out->append("\":");
}

void appendFirmware(std::string* out, const uint8_t fw[3]) {
  out->push_back('"');
  appendUint(out, fw[0]);
  out->push_back('.');
  appendUint(out, fw[1]);
  out->push_back('.');
  appendUint(out, fw[2]);
  out->push_back('"');
}

}  // namespace

// Keys are written in code-point order by hand; the tests re-sort the output to prove it.
std::string sessionJson(const Session& s) {
  const SessionHeader& h = s.header;
  const Calibration& c = h.calibration;
  std::string out;
  out.reserve(512 + s.raw.size() * 48 + s.trajectory.size() * 40);
  out.append("{\"end\":{\"crc32\":");
  appendUint(&out, s.end.crc32);
  out.append(",\"raw_count\":");
  appendUint(&out, s.end.raw_count);
  out.append(",\"traj_count\":");
  appendUint(&out, s.end.traj_count);
  out.append("},\"header\":{");
  appendKey(&out, "accel_range_g");
  appendUint(&out, h.accel_range_g);
  out.append(",\"accel_scale_ng\":");
  appendUint(&out, h.accel_scale_ng);
  out.append(",\"calibration\":{\"accel_bias\":");
  appendArray(&out, c.accel_bias, 3);
  out.append(",\"accel_gain_ppm\":");
  appendArray(&out, c.accel_gain_ppm, 3);
  out.append(",\"gyro_bias\":");
  appendArray(&out, c.gyro_bias, 3);
  out.append(",\"gyro_gain_ppm\":");
  appendArray(&out, c.gyro_gain_ppm, 3);
  out.append(",\"id\":");
  appendUint(&out, c.id);
  out.append(",\"mag_hard_iron\":");
  appendArray(&out, c.mag_hard_iron, 3);
  out.append(",\"mag_soft_iron_ppm\":");
  appendArray(&out, c.mag_soft_iron_ppm, 9);
  out.append("},\"capture_id\":");
  appendUint(&out, h.capture_id);
  out.append(",\"device_id\":\"");
  static const char kHex[] = "0123456789abcdef";
  for (uint8_t b : h.device_id) {
    out.push_back(kHex[b >> 4]);
    out.push_back(kHex[b & 15]);
  }
  out.append("\"");
  if (h.isEndAnchored()) out.append(",\"end_anchored\":true");  // SPEC 9: present only when set
  out.append(",\"firmware\":");
  appendFirmware(&out, h.firmware);
  out.append(",\"gyro_range_dps\":");
  appendUint(&out, h.gyro_range_dps);
  out.append(",\"gyro_scale_udps\":");
  appendUint(&out, h.gyro_scale_udps);
  out.append(",\"has_mag\":");
  out.append(h.hasMag() ? "true" : "false");
  if (h.hasHighG()) {
    const HighGHeader& g = h.highg;
    out.append(",\"highg\":{\"odr_mhz\":");
    appendUint(&out, g.odr_mhz);
    out.append(",\"part\":\"");
    out.append(highGPartName(g.part));
    out.append("\",\"per_frame\":");
    appendUint(&out, g.per_frame);
    out.append(",\"range_g\":");
    appendUint(&out, g.range_g);
    out.append(",\"rotation_ppm\":");
    appendArray(&out, g.rotation_ppm, 9);
    out.append(",\"sample_count\":");
    appendUint(&out, g.sample_count);
    out.append(",\"scale_ng\":");
    appendUint(&out, g.scale_ng);
    out.push_back('}');
  }
  out.append(",\"mag_range_uT\":");
  appendUint(&out, h.mag_range_uT);
  out.append(",\"mag_scale_pT\":");
  appendUint(&out, h.mag_scale_pT);
  out.append(",\"odr_mhz\":");
  appendUint(&out, h.odr_mhz);
  out.append(",\"raw_per_frame\":");
  appendUint(&out, h.raw_per_frame);
  out.append(",\"sample_count\":");
  appendUint(&out, h.sample_count);
  out.append(",\"sensor_model\":\"");
  out.append(sensorModelName(h.sensor_model));
  out.append("\",\"spec_version\":");
  appendUint(&out, h.spec_version);
  out.append(",\"start_unix_ms\":");
  appendUint(&out, h.start_unix_ms);
  out.append(",\"start_uptime_ms\":");
  appendUint(&out, h.start_uptime_ms);
  out.append(",\"traj_per_frame\":");
  appendUint(&out, h.traj_per_frame);
  out.append(",\"traj_stride\":");
  appendUint(&out, h.traj_stride);
  out.append("}");
  if (h.hasHighG()) {
    out.append(",\"highg\":{\"frame_t_us\":[");
    for (size_t i = 0; i < s.highg_frame_t_us.size(); ++i) {
      if (i) out.push_back(',');
      appendInt(&out, s.highg_frame_t_us[i]);
    }
    out.append("],\"samples\":[");
    for (size_t i = 0; i < s.highg.size(); ++i) {
      if (i) out.push_back(',');
      appendArray(&out, s.highg[i].accel, 3);
    }
    out.append("]}");
  }
  out.append(",\"raw\":[");
  const bool mag = h.hasMag();
  for (size_t i = 0; i < s.raw.size(); ++i) {
    const RawSample& r = s.raw[i];
    if (i) out.push_back(',');
    out.push_back('[');
    appendUint(&out, r.dt_us);
    for (int k = 0; k < 3; ++k) out.push_back(','), appendInt(&out, r.accel[k]);
    for (int k = 0; k < 3; ++k) out.push_back(','), appendInt(&out, r.gyro[k]);
    if (mag) {
      for (int k = 0; k < 3; ++k) out.push_back(','), appendInt(&out, r.mag[k]);
    }
    out.push_back(']');
  }
  out.push_back(']');
  appendSignatureJson(&out, s);  // between "raw" and "trajectory" in code-point order
  out.append(",\"trajectory\":[");
  for (size_t i = 0; i < s.trajectory.size(); ++i) {
    const TrajectorySample& t = s.trajectory[i];
    if (i) out.push_back(',');
    out.push_back('[');
    for (int k = 0; k < 3; ++k) appendInt(&out, t.position_mm[k]), out.push_back(',');
    for (int k = 0; k < 3; ++k) appendInt(&out, t.velocity_mmps[k]), out.push_back(',');
    appendUint(&out, t.speed_mmps);
    out.push_back(']');
  }
  out.append("],\"transport\":{\"chunk_bytes\":");
  appendUint(&out, s.chunk_bytes);
  out.append(",\"notifications\":");
  appendUint(&out, s.notifications);
  out.append("}}");
  return out;
}

std::string legacyJson(const LegacyLog& l) {
  std::string out("{\"legacy\":[");
  for (size_t i = 0; i < l.samples.size(); ++i) {
    const LegacySample& s = l.samples[i];
    if (i) out.push_back(',');
    const int32_t v[4] = {s.x_cm, s.y_cm, s.z_cm, s.speed_cmps};
    appendArray(&out, v, 4);
  }
  out.append("],\"transport\":{\"notifications\":");
  appendUint(&out, l.notifications);
  out.append("}}");
  return out;
}

std::string statusJson(const DeviceStatus& s) {
  std::string out("{\"battery_pct\":");
  appendUint(&out, s.battery_pct);
  out.append(",\"captures_held\":");
  appendUint(&out, s.captures_held);
  out.append(",\"firmware\":");
  appendFirmware(&out, s.firmware);
  if (s.status_version >= 2) {  // keys in code-point order: free_heap_bytes, highg, imu
    out.append(",\"free_heap_bytes\":");
    appendUint(&out, s.free_heap_bytes);
    out.append(",\"highg\":\"");
    out.append(statusHighGName(s.highg));
    out.append("\",\"imu\":\"");
    out.append(statusImuName(s.imu));
    out.push_back('"');
  }
  out.append(",\"last_peak_speed_cmps\":");
  appendUint(&out, s.last_peak_speed_cmps);
  out.append(",\"last_result\":\"");
  out.append(commandResultName(s.last_result));
  out.push_back('"');
  if (s.status_version >= 3) {  // "mode" sorts between "last_result" and "mtu"
    out.append(",\"mode\":\"");
    out.append(spec::kModes[(s.vault_flags & spec::kVaultFlagContinuous) ? 1 : 0]);
    out.push_back('"');
  }
  out.append(",\"mtu\":");
  appendUint(&out, s.mtu);
  out.append(",\"oldest_capture_id\":");
  appendUint(&out, s.oldest_capture_id);
  out.append(",\"state\":\"");
  out.append(deviceStateName(s.state));
  out.append("\",\"status_version\":");
  appendUint(&out, s.status_version);
  if (s.status_version >= 3) {
    out.append(",\"vault_capacity\":");
    appendUint(&out, s.vault_capacity);
    out.append((s.vault_flags & spec::kVaultFlagFull) ? ",\"vault_full\":true" : ",\"vault_full\":false");
    out.append((s.vault_flags & spec::kVaultFlagStorageError) ? ",\"vault_storage_error\":true"
                                                              : ",\"vault_storage_error\":false");
  }
  out.push_back('}');
  return out;
}

std::string commandJson(const ControlCommand& c) {
  const std::string op = std::string("\"op\":\"") + commandOpName(static_cast<uint8_t>(c.op)) + "\"";
  std::string out("{");
  switch (c.op) {
    case CommandOp::StartTransfer:
      out.append("\"capture_id\":");
      appendUint(&out, c.capture_id);
      out.append("," + op);
      break;
    case CommandOp::Resend:
      out.append("\"capture_id\":");
      appendUint(&out, c.capture_id);
      out.append(",\"from_seq\":");
      appendUint(&out, c.from_seq);
      out.append("," + op + ",\"to_seq\":");
      appendUint(&out, c.to_seq);
      break;
    case CommandOp::Ack:
      out.append("\"capture_id\":");
      appendUint(&out, c.capture_id);
      out.append(",\"crc32\":");
      appendUint(&out, c.crc32);
      out.append("," + op);
      break;
    case CommandOp::SetTime:
      out.append(op + ",\"unix_ms\":");
      appendUint(&out, c.unix_ms);
      break;
    case CommandOp::SetSecret: out.append(setSecretJson(c)); break;
    case CommandOp::SetMode:
      out.append("\"mode\":");
      appendUint(&out, c.mode);
      out.append("," + op);
      break;
    case CommandOp::DeleteThrow:
      out.append(op + ",\"throw_id\":");
      appendUint(&out, c.throw_id);
      break;
    case CommandOp::StartCapture:
    case CommandOp::Abort:
    case CommandOp::ListHeld: out.append(op); break;
  }
  out.push_back('}');
  return out;
}

}  // namespace host
}  // namespace frame_spec
}  // namespace moladis

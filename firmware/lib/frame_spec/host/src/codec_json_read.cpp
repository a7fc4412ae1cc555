// Canonical JSON reading: sessions, legacy logs, status and control commands from their JSON
// forms (split out of codec.cpp unchanged).
#include "moladis/frame_spec/host/codec.h"
#include "moladis/frame_spec/host/signature.h"

#include "codec_detail.h"

#include <string.h>

#include <limits>
#include <memory>
#include <type_traits>

namespace moladis {
namespace frame_spec {
namespace host {
using detail::hexDigit;
namespace {

// ---- canonical JSON reading -----------------------------------------------------------

// Reads typed fields out of one JSON object, remembering the first error.
class FieldReader {
 public:
  FieldReader(const Json& obj, const std::string& where, std::string* why) : obj_(obj), where_(where), why_(why) {
    if (obj.kind != Json::Kind::Object) fail(FrameResult::BadField, where + ": expected an object");
  }

  bool ok() const { return error_.ok(); }
  FrameError error() const { return error_; }

  const Json* need(const char* key, Json::Kind kind, const char* kind_name) {
    if (!ok()) return nullptr;
    const Json* v = obj_.find(key);
    if (v == nullptr) {
      fail(FrameResult::BadField, where_ + "." + key + ": missing");
      return nullptr;
    }
    if (v->kind != kind) {
      fail(FrameResult::BadField, where_ + "." + key + ": expected " + kind_name);
      return nullptr;
    }
    return v;
  }

  template <typename T>
  void integer(const char* key, T* out) {
    if (!ok()) return;
    const Json* v = obj_.find(key);
    if (v == nullptr) return fail(FrameResult::BadField, where_ + "." + key + ": missing");
    convert(*v, std::string(key), out);
  }

  template <typename T>
  void integers(const char* key, T* out, size_t n) {
    const Json* v = need(key, Json::Kind::Array, "an array");
    if (v == nullptr) return;
    if (v->items.size() != n) {
      fail(FrameResult::BadField, where_ + "." + key + ": expected " + std::to_string(n) + " integers, got " +
                                      std::to_string(v->items.size()));
      return;
    }
    for (size_t i = 0; i < n && ok(); ++i) convert(v->items[i], std::string(key) + "[" + std::to_string(i) + "]", &out[i]);
  }

  // One value of an integer array row, with the row's own name in errors.
  template <typename T>
  void convert(const Json& v, const std::string& name, T* out) {
    if (!ok()) return;
    // An integer literal beyond 64 bits is a number that does not fit, not a wrong type.
    if (v.kind == Json::Kind::Number && v.text.find_first_of(".eE") == std::string::npos) return outOfRange(name, v);
    if (v.kind != Json::Kind::Int) {
      fail(FrameResult::BadField, where_ + "." + name + ": expected an integer");
      return;
    }
    if (std::is_signed<T>::value) {
      int64_t x = 0;
      if (!v.toInt64(std::numeric_limits<T>::min(), std::numeric_limits<T>::max(), &x)) return outOfRange(name, v);
      *out = static_cast<T>(x);
    } else {
      uint64_t x = 0;
      if (!v.toUint64(std::numeric_limits<T>::max(), &x)) return outOfRange(name, v);
      *out = static_cast<T>(x);
    }
  }

  void fail(FrameResult r, const std::string& text) {
    if (!ok()) return;
    error_ = frameError(r, 0);
    if (why_ != nullptr) *why_ = text;
  }

 private:
  void outOfRange(const std::string& name, const Json& v) {
    fail(FrameResult::ValueOutOfRange, where_ + "." + name + ": " + jsonCanonical(v) + " does not fit the field");
  }

  const Json& obj_;
  std::string where_;
  std::string* why_;
  FrameError error_ = frameOk();
};

bool parseDeviceId(const std::string& s, uint8_t out[6]) {
  if (s.size() != 12) return false;
  for (size_t i = 0; i < 6; ++i) {
    const unsigned char hi = static_cast<unsigned char>(s[2 * i]);
    const unsigned char lo = static_cast<unsigned char>(s[2 * i + 1]);
    // Canonical form is lowercase only.
    if ((hi >= 'A' && hi <= 'F') || (lo >= 'A' && lo <= 'F')) return false;
    const int h = hexDigit(hi), l = hexDigit(lo);
    if (h < 0 || l < 0) return false;
    out[i] = static_cast<uint8_t>(h * 16 + l);
  }
  return true;
}

// "M.m.p" with each part a decimal 0..255 written without leading zeros.
bool parseFirmware(const std::string& s, uint8_t out[3]) {
  size_t i = 0;
  for (int part = 0; part < 3; ++part) {
    if (part > 0) {
      if (i >= s.size() || s[i] != '.') return false;
      ++i;
    }
    const size_t start = i;
    uint32_t v = 0;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9' && i - start < 4) v = v * 10 + static_cast<uint32_t>(s[i++] - '0');
    if (i == start || (s[start] == '0' && i - start > 1) || v > 255) return false;
    out[part] = static_cast<uint8_t>(v);
  }
  return i == s.size();
}

void readFirmware(FieldReader& r, const char* where, uint8_t out[3]) {
  const Json* fw = r.need("firmware", Json::Kind::String, "a string");
  if (fw == nullptr || parseFirmware(fw->text, out)) return;
  r.fail(FrameResult::ValueOutOfRange,
         std::string(where) + ".firmware: expected \"major.minor.patch\" of 0..255, got \"" + fw->text + "\"");
}

}  // namespace

namespace {

// header.highg and the session's top-level highg (SPEC 4.5, 9).
FrameError highGFromJson(const Json& gj, const Json& top_json, Session* s, std::string* why) {
  HighGHeader& g = s->header.highg;
  FieldReader r(gj, "header.highg", why);
  if (gj.kind != Json::Kind::Object) {
    r.fail(FrameResult::BadField, "header.highg: expected an object");
    return r.error();
  }
  if (const Json* part = r.need("part", Json::Kind::String, "a string")) {
    g.part = highGPartFromName(part->text.c_str());
    if (g.part == 0) r.fail(FrameResult::ValueOutOfRange, "header.highg.part: unknown part \"" + part->text + "\"");
  }
  r.integer("per_frame", &g.per_frame);
  r.integer("range_g", &g.range_g);
  r.integer("scale_ng", &g.scale_ng);
  r.integer("odr_mhz", &g.odr_mhz);
  r.integer("sample_count", &g.sample_count);
  r.integers("rotation_ppm", g.rotation_ppm, 9);
  if (!r.ok()) return r.error();
  FieldReader top(top_json, "session", why);
  const Json* hj = top.need("highg", Json::Kind::Object, "an object");
  if (!top.ok()) return top.error();
  FieldReader hr(*hj, "highg", why);
  const Json* times = hr.need("frame_t_us", Json::Kind::Array, "an array");
  const Json* samples = hr.need("samples", Json::Kind::Array, "an array");
  if (!hr.ok()) return hr.error();
  s->highg_frame_t_us.resize(times->items.size());
  for (size_t i = 0; i < times->items.size(); ++i) {
    hr.convert(times->items[i], "frame_t_us[" + std::to_string(i) + "]", &s->highg_frame_t_us[i]);
  }
  s->highg.resize(samples->items.size());
  for (size_t i = 0; i < samples->items.size() && hr.ok(); ++i) {
    const Json& row = samples->items[i];
    const std::string name = "samples[" + std::to_string(i) + "]";
    if (row.kind != Json::Kind::Array || row.items.size() != 3) {
      hr.fail(row.kind != Json::Kind::Array ? FrameResult::BadField : FrameResult::ValueOutOfRange,
              "highg." + name + ": expected an array of 3 integers");
      break;
    }
    for (int k = 0; k < 3; ++k) hr.convert(row.items[k], name, &s->highg[i].accel[k]);
  }
  if (!hr.ok()) return hr.error();
  const uint32_t per = g.per_frame ? g.per_frame : 1;
  if (s->highg.size() != g.sample_count || s->highg_frame_t_us.size() != (s->highg.size() + per - 1) / per) {
    hr.fail(FrameResult::ValueOutOfRange, "highg: header.highg wants " + std::to_string(g.sample_count) +
                                              " samples in frames of " + std::to_string(g.per_frame) + ", got " +
                                              std::to_string(s->highg.size()) + " samples and " +
                                              std::to_string(s->highg_frame_t_us.size()) + " frame times");
  }
  return hr.error();
}

}  // namespace

FrameError sessionFromJson(const Json& json, Session* s, std::string* why) {
  *s = Session();
  FieldReader top(json, "session", why);
  const Json* hj = top.need("header", Json::Kind::Object, "an object");
  const Json* rawj = top.need("raw", Json::Kind::Array, "an array");
  if (!top.ok()) return top.error();
  // A session without trajectory may leave the key out (as testee-py allows).
  static const Json kNoRows = [] {
    Json j;
    j.kind = Json::Kind::Array;
    return j;
  }();
  const Json* trajj = json.find("trajectory") ? top.need("trajectory", Json::Kind::Array, "an array") : &kNoRows;
  if (!top.ok()) return top.error();

  SessionHeader& h = s->header;
  FieldReader r(*hj, "header", why);
  r.integer("spec_version", &h.spec_version);
  if (r.ok() && h.spec_version != kSpecVersion && h.spec_version != kSpecVersionHighG) {
    r.fail(FrameResult::ValueOutOfRange, "header.spec_version: expected 1 or 2, got " + std::to_string(h.spec_version));
  }
  if (r.ok() && h.hasHighG() != (hj->find("highg") != nullptr)) {
    r.fail(FrameResult::ValueOutOfRange, "header.highg: needed exactly when spec_version is 2");
  }
  if (const Json* model = r.need("sensor_model", Json::Kind::String, "a string")) {
    h.sensor_model = sensorModelFromName(model->text.c_str());
    if (h.sensor_model == 0) r.fail(FrameResult::ValueOutOfRange, "header.sensor_model: unknown model \"" + model->text + "\"");
  }
  if (const Json* id = r.need("device_id", Json::Kind::String, "a string")) {
    if (!parseDeviceId(id->text, h.device_id)) {
      r.fail(FrameResult::ValueOutOfRange, "header.device_id: expected 12 lowercase hex digits, got \"" + id->text + "\"");
    }
  }
  readFirmware(r, "header", h.firmware);
  if (const Json* mag = r.need("has_mag", Json::Kind::Bool, "true or false")) h.flags = mag->boolean ? kFlagHasMag : 0;
  if (const Json* anchored = hj->find("end_anchored")) {  // SPEC 9: absent means false
    if (anchored->kind != Json::Kind::Bool) {
      r.fail(FrameResult::ValueOutOfRange, "header.end_anchored: expected true or false");
    } else if (anchored->boolean) {
      h.flags = static_cast<uint8_t>(h.flags | kFlagEndAnchored);
    }
  }
  r.integer("capture_id", &h.capture_id);
  r.integer("sample_count", &h.sample_count);
  r.integer("odr_mhz", &h.odr_mhz);
  r.integer("accel_range_g", &h.accel_range_g);
  r.integer("gyro_range_dps", &h.gyro_range_dps);
  r.integer("mag_range_uT", &h.mag_range_uT);
  r.integer("accel_scale_ng", &h.accel_scale_ng);
  r.integer("gyro_scale_udps", &h.gyro_scale_udps);
  r.integer("mag_scale_pT", &h.mag_scale_pT);
  r.integer("start_unix_ms", &h.start_unix_ms);
  r.integer("start_uptime_ms", &h.start_uptime_ms);
  r.integer("raw_per_frame", &h.raw_per_frame);
  r.integer("traj_per_frame", &h.traj_per_frame);
  r.integer("traj_stride", &h.traj_stride);
  if (!r.ok()) return r.error();
  const Json* cj = r.need("calibration", Json::Kind::Object, "an object");
  if (!r.ok()) return r.error();
  Calibration& c = h.calibration;
  FieldReader cr(*cj, "header.calibration", why);
  cr.integer("id", &c.id);
  cr.integers("accel_bias", c.accel_bias, 3);
  cr.integers("accel_gain_ppm", c.accel_gain_ppm, 3);
  cr.integers("gyro_bias", c.gyro_bias, 3);
  cr.integers("gyro_gain_ppm", c.gyro_gain_ppm, 3);
  cr.integers("mag_hard_iron", c.mag_hard_iron, 3);
  cr.integers("mag_soft_iron_ppm", c.mag_soft_iron_ppm, 9);
  if (!cr.ok()) return cr.error();
  if (h.hasHighG()) {
    const FrameError e = highGFromJson(*hj->find("highg"), json, s, why);
    if (!e.ok()) return e;
  }
  if (headerCheck(h) != FrameResult::Ok) {
    r.fail(FrameResult::ValueOutOfRange, "header: a field the decoder would refuse (sample_count, odr_mhz or per-frame count 0)");
    return r.error();
  }

  const size_t width = h.hasMag() ? 10 : 7;
  s->raw.resize(rawj->items.size());
  for (size_t i = 0; i < rawj->items.size(); ++i) {
    const Json& row = rawj->items[i];
    const std::string name = "raw[" + std::to_string(i) + "]";
    if (row.kind != Json::Kind::Array) {
      top.fail(FrameResult::BadField, "session." + name + ": expected an array");
      return top.error();
    }
    if (row.items.size() != width) {
      top.fail(FrameResult::ValueOutOfRange, "session." + name + ": expected " + std::to_string(width) + " integers");
      return top.error();
    }
    RawSample& x = s->raw[i];
    top.convert(row.items[0], name + "[0]", &x.dt_us);
    if (top.ok() && x.dt_us > 0xFFFF) {
      top.fail(FrameResult::ValueOutOfRange, "session." + name + "[0]: dt_us " + std::to_string(x.dt_us) + " above 65535");
    }
    for (int k = 0; k < 3; ++k) top.convert(row.items[1 + k], name, &x.accel[k]);
    for (int k = 0; k < 3; ++k) top.convert(row.items[4 + k], name, &x.gyro[k]);
    for (int k = 0; k < 3; ++k) {
      if (width == 10) {
        top.convert(row.items[7 + k], name, &x.mag[k]);
      } else {
        x.mag[k] = 0;
      }
    }
    if (!top.ok()) return top.error();
  }
  s->trajectory.resize(trajj->items.size());
  for (size_t i = 0; i < trajj->items.size(); ++i) {
    const Json& row = trajj->items[i];
    const std::string name = "trajectory[" + std::to_string(i) + "]";
    if (row.kind != Json::Kind::Array) {
      top.fail(FrameResult::BadField, "session." + name + ": expected an array");
      return top.error();
    }
    if (row.items.size() != 7) {
      top.fail(FrameResult::ValueOutOfRange, "session." + name + ": expected 7 integers");
      return top.error();
    }
    TrajectorySample& t = s->trajectory[i];
    for (int k = 0; k < 3; ++k) top.convert(row.items[k], name, &t.position_mm[k]);
    for (int k = 0; k < 3; ++k) top.convert(row.items[3 + k], name, &t.velocity_mmps[k]);
    top.convert(row.items[6], name, &t.speed_mmps);
    if (!top.ok()) return top.error();
  }
  if (s->raw.size() != h.sample_count || s->trajectory.size() != trajectoryCount(h)) {
    top.fail(FrameResult::ValueOutOfRange, "session: header wants " + std::to_string(h.sample_count) + " raw and " +
                                             std::to_string(trajectoryCount(h)) + " trajectory samples, got " +
                                             std::to_string(s->raw.size()) + " and " + std::to_string(s->trajectory.size()));
    return top.error();
  }
  {
    const FrameError e = signatureFromJson(json, s, why);
    if (!e.ok()) return e;
  }
  // end and transport are results of encoding, not inputs; read them when present.
  if (const Json* ej = json.find("end")) {
    FieldReader er(*ej, "end", why);
    er.integer("raw_count", &s->end.raw_count);
    er.integer("traj_count", &s->end.traj_count);
    er.integer("crc32", &s->end.crc32);
    if (!er.ok()) return er.error();
  }
  if (const Json* tj = json.find("transport")) {
    FieldReader tr(*tj, "transport", why);
    tr.integer("chunk_bytes", &s->chunk_bytes);
    tr.integer("notifications", &s->notifications);
    if (!tr.ok()) return tr.error();
  }
  return frameOk();
}

FrameError legacyFromJson(const Json& json, LegacyLog* l, std::string* why) {
  *l = LegacyLog();
  FieldReader top(json, "session", why);
  const Json* rows = top.need("legacy", Json::Kind::Array, "an array");
  if (!top.ok()) return top.error();
  for (size_t i = 0; i < rows->items.size(); ++i) {
    const Json& row = rows->items[i];
    const std::string name = "legacy[" + std::to_string(i) + "]";
    if (row.kind != Json::Kind::Array) {
      top.fail(FrameResult::BadField, "session." + name + ": expected an array");
      return top.error();
    }
    if (row.items.size() != 4) {
      top.fail(FrameResult::ValueOutOfRange, "session." + name + ": expected 4 integers");
      return top.error();
    }
    int32_t v[4] = {0, 0, 0, 0};
    for (int k = 0; k < 4; ++k) top.convert(row.items[k], name, &v[k]);
    if (!top.ok()) return top.error();
    l->samples.push_back(LegacySample{v[0], v[1], v[2], v[3]});
  }
  if (const Json* tj = json.find("transport")) {
    FieldReader tr(*tj, "transport", why);
    tr.integer("notifications", &l->notifications);
    if (!tr.ok()) return tr.error();
  }
  return frameOk();
}

namespace {
bool modeFromName(const std::string& name, uint8_t* out) {
  for (uint8_t i = 0; i < spec::kModesCount; ++i) {
    if (name == spec::kModes[i]) {
      *out = i;
      return true;
    }
  }
  return false;
}
}  // namespace

FrameError statusFromJson(const Json& json, DeviceStatus* s, std::string* why) {
  *s = DeviceStatus{};
  FieldReader r(json, "status", why);
  r.integer("status_version", &s->status_version);
  r.integer("battery_pct", &s->battery_pct);
  readFirmware(r, "status", s->firmware);
  r.integer("mtu", &s->mtu);
  r.integer("captures_held", &s->captures_held);
  r.integer("oldest_capture_id", &s->oldest_capture_id);
  r.integer("last_peak_speed_cmps", &s->last_peak_speed_cmps);
  if (const Json* st = r.need("state", Json::Kind::String, "a string")) {
    if (!deviceStateFromName(st->text.c_str(), &s->state)) r.fail(FrameResult::BadField, "status.state: unknown \"" + st->text + "\"");
  }
  if (const Json* lr = r.need("last_result", Json::Kind::String, "a string")) {
    if (!commandResultFromName(lr->text.c_str(), &s->last_result)) {
      r.fail(FrameResult::BadField, "status.last_result: unknown \"" + lr->text + "\"");
    }
  }
  if (s->status_version != 1) {  // version 2 names the IMU, the add-on and the free heap
    r.integer("free_heap_bytes", &s->free_heap_bytes);
    if (const Json* imu = r.need("imu", Json::Kind::String, "a string")) {
      if (!statusImuFromName(imu->text.c_str(), &s->imu)) r.fail(FrameResult::BadField, "status.imu: unknown \"" + imu->text + "\"");
    }
    if (const Json* hg = r.need("highg", Json::Kind::String, "a string")) {
      if (!statusHighGFromName(hg->text.c_str(), &s->highg)) {
        r.fail(FrameResult::BadField, "status.highg: unknown \"" + hg->text + "\"");
      }
    }
  }
  if (s->status_version >= 3) {  // version 3: continuous mode and the vault
    r.integer("vault_capacity", &s->vault_capacity);
    const Json* mode = r.need("mode", Json::Kind::String, "a string");
    uint8_t m = 0;
    if (mode && !modeFromName(mode->text, &m)) r.fail(FrameResult::BadField, "status.mode: unknown \"" + mode->text + "\"");
    if (m == 1) s->vault_flags |= spec::kVaultFlagContinuous;
    const Json* full = json.find("vault_full");
    const Json* storage = json.find("vault_storage_error");
    if (full && full->kind == Json::Kind::Bool && full->boolean) s->vault_flags |= spec::kVaultFlagFull;
    if (storage && storage->kind == Json::Kind::Bool && storage->boolean) s->vault_flags |= spec::kVaultFlagStorageError;
  }
  return r.error();
}

FrameError commandFromJson(const Json& json, ControlCommand* c, std::string* why) {
  *c = ControlCommand{};
  FieldReader r(json, "command", why);
  const Json* op = r.need("op", Json::Kind::String, "a string");
  if (op == nullptr) return r.error();
  uint8_t code = 0;
  if (!commandOpFromName(op->text.c_str(), &code)) {
    r.fail(FrameResult::UnknownCommand, "command.op: unknown \"" + op->text + "\"");
    return r.error();
  }
  c->op = static_cast<CommandOp>(code);
  switch (c->op) {
    case CommandOp::StartTransfer: r.integer("capture_id", &c->capture_id); break;
    case CommandOp::Resend:
      r.integer("capture_id", &c->capture_id);
      r.integer("from_seq", &c->from_seq);
      r.integer("to_seq", &c->to_seq);
      break;
    case CommandOp::Ack:
      r.integer("capture_id", &c->capture_id);
      r.integer("crc32", &c->crc32);
      break;
    case CommandOp::SetTime: r.integer("unix_ms", &c->unix_ms); break;
    case CommandOp::SetSecret: return setSecretFromJson(json, c, why);
    case CommandOp::SetMode: r.integer("mode", &c->mode); break;
    case CommandOp::DeleteThrow: r.integer("throw_id", &c->throw_id); break;
    case CommandOp::StartCapture:
    case CommandOp::Abort:
    case CommandOp::ListHeld: break;
  }
  return r.error();
}

}  // namespace host
}  // namespace frame_spec
}  // namespace moladis

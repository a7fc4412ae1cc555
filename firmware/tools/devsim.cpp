// moladis-devsim: the host build of the real device core, driven by a capture CSV.
//
//   moladis-devsim CAPTURE.csv --mtu 247 --out CAPTURE.log [--drop 5,17] [--dup 3]
//       [--sensor lsm9ds1_16g] [--capture-id N] [--unix-ms N] [--resend-dropped]
//       [--device-id HEX12]
//       [--notifications-out NOTIFICATIONS.json] [--highg adxl375|h3lis331dl] [--free-heap N]
//   moladis-devsim --continuous SESSION.csv [--sensor lsm9ds1_16g] [--highg adxl375|h3lis331dl] [--timing]
//       [--held-streams DIR [--mtu 247] [--unix-ms N]]
//       (a whole session through the detector and the pipeline; --held-streams: then through
//       the whole device core in continuous mode, writing each held throw's stream and summary
//       into DIR: devsim_continuous.cpp)
//
// --device-id: the header's device_id (12 hex digits, transmitted order; default the rig's
// 1032547698ba). The web app's simulated device uses SPEC 4.1's reserved ffffffffffff, so the
// server can tell its throws from a real device's.
//
// The status (version 2) names the IMU of --sensor, the --highg add-on ("none" without it) and
// --free-heap bytes: the host has no mbed heap, so without the option it reports 0 (= not
// measured, SPEC 7).
//
// --highg: a high-g add-on beside the IMU (SPEC 4.5): it reads the CSV's hx_g,hy_g,hz_g
// columns when there are any (13 columns, or 10 without the magnetometer), else the CSV's
// accelerometer columns (the true specific force of an unsaturated sensor's CSV), interpolated
// to the part's rate, and the capture goes out as spec_version 2.
//
// The CSV (time_s,ax_g,...,gz_dps[,mx_uT,my_uT,mz_uT][,hx_g,hy_g,hz_g], calibrated units, as
// `moladis simulate` writes it) is turned into the sensor's int16 counts, replayed through a fake IMU
// into the state machine (left button, 20 s stabilisation, capture), processed by the
// on-device pipeline, and sent through a fake BLE link at the given MTU after a
// START_TRANSFER. The capture log (SPEC 5: u16 LE length + notification value, in arrival
// order) is what the browser would record: a dropped notification is absent, a duplicated
// one appears twice; with --resend-dropped the simulated app then asks for the dropped ones
// with RESEND and they are appended where they would arrive, at the end.
// stdout: one JSON line (capture_id, samples, notifications, bytes, peak_speed_mps and its
// interval's ends, crc32...).
// Exit status: 0 ok, 2 bad arguments or input, 1 the device failed.
#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <algorithm>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "capture_csv.h"
#include "devsim_continuous.h"
#include "device_rig.h"
#include "moladis/core/pipeline.h"

namespace {

using moladis::core::DeviceState;

constexpr int kExitBadInput = 2;

struct Options {
  std::string csv;
  std::string out;
  std::string notifications_out;
  uint16_t mtu = 247;
  std::set<uint32_t> drop;
  std::set<uint32_t> dup;
  std::string sensor = "lsm9ds1_16g";
  uint16_t capture_id = 1;
  bool have_unix_ms = false;
  uint64_t unix_ms = 0;
  bool resend_dropped = false;
  std::string highg;              // "" = no add-on
  uint32_t free_heap_bytes = 0;   // status free_heap_bytes; 0 = not measured
  moladis::core::DeviceIdentity identity = moladis::fakes::DeviceRig::identity();
};

void usage(FILE* f) {
  fprintf(f,
          "usage: moladis-devsim CAPTURE.csv --mtu 247 --out CAPTURE.log [--drop 5,17] [--dup 3]\n"
          "       [--sensor lsm9ds1_16g|lsm9ds1_8g|bmi270] [--capture-id N] [--unix-ms N]\n"
          "       [--resend-dropped] [--notifications-out FILE.json] [--highg adxl375|h3lis331dl]\n"
          "       [--free-heap BYTES] [--device-id HEX12]\n"
          "       moladis-devsim --continuous SESSION.csv [--sensor NAME] [--highg PART] [--timing] [--timing-ref REF.csv]\n"
          "       [--held-streams DIR [--mtu 247] [--unix-ms N]]\n");
}

bool parseUnsigned(const char* text, uint64_t max, uint64_t* out) {
  if (text == nullptr || *text == '\0') return false;
  char* end = nullptr;
  const unsigned long long v = strtoull(text, &end, 10);
  if (*end != '\0' || text[0] == '-' || v > max) return false;
  *out = v;
  return true;
}

bool parseList(const char* text, std::set<uint32_t>* out) {
  std::string s(text == nullptr ? "" : text);
  size_t pos = 0;
  while (pos <= s.size()) {
    const size_t comma = s.find(',', pos);
    const std::string item = s.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    uint64_t v;
    if (!parseUnsigned(item.c_str(), 65535, &v)) return false;
    out->insert(static_cast<uint32_t>(v));
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return true;
}

bool parseArgs(int argc, char** argv, Options* o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* name) -> const char* {
      if (i + 1 >= argc) {
        fprintf(stderr, "moladis-devsim: %s needs a value\n", name);
        return nullptr;
      }
      return argv[++i];
    };
    uint64_t v = 0;
    if (a == "--mtu") {
      const char* t = value("--mtu");
      if (t == nullptr || !parseUnsigned(t, 65535, &v) || v < 23 || v > 517) {
        fprintf(stderr, "moladis-devsim: --mtu: expected an ATT MTU 23..517, got '%s'\n", t ? t : "");
        return false;
      }
      o->mtu = static_cast<uint16_t>(v);
    } else if (a == "--out") {
      const char* t = value("--out");
      if (t == nullptr) return false;
      o->out = t;
    } else if (a == "--notifications-out") {
      const char* t = value("--notifications-out");
      if (t == nullptr) return false;
      o->notifications_out = t;
    } else if (a == "--drop" || a == "--dup") {
      const char* t = value(a.c_str());
      if (t == nullptr || !parseList(t, a == "--drop" ? &o->drop : &o->dup)) {
        fprintf(stderr, "moladis-devsim: %s: expected comma-separated seq numbers, got '%s'\n",
                a.c_str(), t ? t : "");
        return false;
      }
    } else if (a == "--sensor") {
      const char* t = value("--sensor");
      if (t == nullptr) return false;
      o->sensor = t;
    } else if (a == "--capture-id") {
      const char* t = value("--capture-id");
      if (t == nullptr || !parseUnsigned(t, 0xFFFE, &v) || v == 0) {
        fprintf(stderr, "moladis-devsim: --capture-id: expected 1..65534, got '%s'\n", t ? t : "");
        return false;
      }
      o->capture_id = static_cast<uint16_t>(v);
    } else if (a == "--unix-ms") {
      const char* t = value("--unix-ms");
      if (t == nullptr || !parseUnsigned(t, UINT64_MAX, &v)) {
        fprintf(stderr, "moladis-devsim: --unix-ms: expected milliseconds since 1970, got '%s'\n",
                t ? t : "");
        return false;
      }
      o->have_unix_ms = true;
      o->unix_ms = v;
    } else if (a == "--highg") {
      const char* t = value("--highg");
      if (t == nullptr || (strcmp(t, "adxl375") != 0 && strcmp(t, "h3lis331dl") != 0)) {
        fprintf(stderr, "moladis-devsim: --highg: expected adxl375 or h3lis331dl, got '%s'\n", t ? t : "");
        return false;
      }
      o->highg = t;
    } else if (a == "--free-heap") {
      const char* t = value("--free-heap");
      if (t == nullptr || !parseUnsigned(t, UINT32_MAX, &v)) {
        fprintf(stderr, "moladis-devsim: --free-heap: expected bytes 0..4294967295, got '%s'\n", t ? t : "");
        return false;
      }
      o->free_heap_bytes = static_cast<uint32_t>(v);
    } else if (a == "--device-id") {
      const char* t = value("--device-id");
      bool ok = t != nullptr && strlen(t) == 12;
      for (int k = 0; ok && k < 6; ++k) {
        char pair[3] = {t[2 * k], t[2 * k + 1], 0};
        char* end = nullptr;
        const unsigned long b = strtoul(pair, &end, 16);
        ok = *end == '\0' && isxdigit(static_cast<unsigned char>(pair[0])) && isxdigit(static_cast<unsigned char>(pair[1]));
        o->identity.device_id[k] = static_cast<uint8_t>(b);
      }
      if (!ok) {
        fprintf(stderr, "moladis-devsim: --device-id: expected 12 hex digits, got '%s'\n", t ? t : "");
        return false;
      }
    } else if (a == "--resend-dropped") {
      o->resend_dropped = true;
    } else if (a == "-h" || a == "--help") {
      usage(stdout);
      exit(0);
    } else if (!a.empty() && a[0] == '-') {
      fprintf(stderr, "moladis-devsim: unknown option '%s'\n", a.c_str());
      return false;
    } else if (o->csv.empty()) {
      o->csv = a;
    } else {
      fprintf(stderr, "moladis-devsim: expected one CAPTURE.csv, got a second '%s'\n", a.c_str());
      return false;
    }
  }
  if (o->csv.empty() || o->out.empty()) {
    fprintf(stderr, "moladis-devsim: CAPTURE.csv and --out are required\n");
    return false;
  }
  return true;
}

std::string hex(const std::vector<uint8_t>& bytes) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  s.reserve(bytes.size() * 2);
  for (uint8_t b : bytes) {
    s.push_back(digits[b >> 4]);
    s.push_back(digits[b & 15]);
  }
  return s;
}

uint16_t seqOf(const std::vector<uint8_t>& n) { return static_cast<uint16_t>(n[0] | (n[1] << 8)); }

void appendRecord(std::vector<uint8_t>* log, const std::vector<uint8_t>& n) {
  log->push_back(static_cast<uint8_t>(n.size()));
  log->push_back(static_cast<uint8_t>(n.size() >> 8));
  log->insert(log->end(), n.begin(), n.end());
}

bool writeFile(const std::string& path, const std::string& data) {
  std::ofstream f(path, std::ios::binary);
  f.write(data.data(), static_cast<std::streamsize>(data.size()));
  return static_cast<bool>(f);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace moladis;
  for (int i = 1; i < argc; ++i) {
    if (strcmp(argv[i], "--continuous") == 0) return tools::runContinuous(argc, argv);
  }
  Options opt;
  if (!parseArgs(argc, argv, &opt)) {
    usage(stderr);
    return kExitBadInput;
  }
  const core::SensorConfig* known = core::sensorConfigByName(opt.sensor.c_str());
  if (known == nullptr) {
    std::string names;
    for (uint32_t i = 0; i < core::kSensorConfigCount; ++i) {
      names += (i ? ", " : "") + std::string(core::kSensorConfigs[i]->name);
    }
    fprintf(stderr, "moladis-devsim: --sensor: expected one of %s, got '%s'\n", names.c_str(),
            opt.sensor.c_str());
    return kExitBadInput;
  }
  tools::CsvCapture csv;
  std::string error;
  if (!tools::readCaptureCsv(opt.csv, &csv, &error)) {
    fprintf(stderr, "moladis-devsim: %s\n", error.c_str());
    return kExitBadInput;
  }
  // A CSV without magnetometer columns is a capture without magnetometer.
  core::SensorConfig sensor = *known;
  if (!csv.has_mag) {
    sensor.has_mag = false;
    sensor.mag_range_uT = 0;
    sensor.mag_scale_pT = 0;
  }
  std::vector<core::ImuReading> readings;
  const uint32_t saturated = tools::captureToReadings(csv, sensor, &readings);
  if (readings.size() > core::kCaptureSamples) {
    fprintf(stderr, "moladis-devsim: %zu samples in %s; the device keeps the first %u (6 s)\n",
            readings.size(), opt.csv.c_str(), core::kCaptureSamples);
  }

  fakes::DeviceRig rig(sensor, core::kDefaultDeviceSettings, core::calibrationIdentity(), opt.identity);
  rig.device.setNextCaptureId(opt.capture_id);
  rig.device.setBatteryPercent(87);
  if (opt.have_unix_ms) rig.setTime(opt.unix_ms);
  const core::HighGConfig& highg_config =
      opt.highg == "h3lis331dl" ? core::kH3lis331dl_400g : core::kAdxl375_800Hz;
  fakes::FakeHighG highg(highg_config, rig.clock);
  const core::ImuKind imu_kind = sensor.model == frame_spec::SensorModel::Lsm9ds1        ? core::ImuKind::Lsm9ds1
                                 : sensor.model == frame_spec::SensorModel::Bmi270Bmm150 ? core::ImuKind::Bmi270Bmm150
                                                                                          : core::ImuKind::None;
  rig.device.setBootReport(core::BootReport{imu_kind, opt.highg.empty() ? core::HighGKind::None : highg_config.kind,
                                            opt.free_heap_bytes});
  if (opt.highg.empty()) {
    rig.capture(readings);
  } else {
    rig.device.attachHighG(&highg);
    rig.device.pressLeft();
    while (rig.device.state() == DeviceState::Stabilising) rig.advance(10);
    const uint32_t start_us = rig.clock.now_ms * 1000u;
    rig.imu.replay(readings, start_us);
    replayHighG(csv, start_us, &highg);
    while (rig.device.state() == DeviceState::Capturing || rig.device.state() == DeviceState::Processing) {
      rig.advance(10);
    }
  }
  if (rig.device.state() != DeviceState::Ready) {
    fprintf(stderr, "moladis-devsim: the device did not finish the capture (state %s)\n",
            frame_spec::deviceStateName(static_cast<uint8_t>(rig.device.state())));
    return 1;
  }
  const core::CaptureSlot* slot = rig.store->oldestHeld();
  if (slot->long_gaps > 0) {
    fprintf(stderr, "moladis-devsim: %u time steps above 65535 us in %s were stored as 65535 us\n",
            slot->long_gaps, opt.csv.c_str());
  }

  rig.connect(opt.mtu);
  const core::CommandResult started = rig.startTransfer(frame_spec::kOldestCapture);
  if (started != core::CommandResult::Ok) {
    fprintf(stderr, "moladis-devsim: START_TRANSFER answered %s\n",
            frame_spec::commandResultName(static_cast<uint8_t>(started)));
    return 1;
  }
  rig.drain();
  const frame_spec::SessionEncoder* encoder = rig.device.transferEncoder();
  const std::vector<std::vector<uint8_t>> sent = rig.ble.notifications;
  const uint32_t count = encoder->notificationCount();
  for (uint32_t s : opt.drop) {
    if (s >= count) {
      fprintf(stderr, "moladis-devsim: --drop %u: the transfer has notifications 0..%u\n", s, count - 1);
      return kExitBadInput;
    }
  }
  for (uint32_t s : opt.dup) {
    if (s >= count) {
      fprintf(stderr, "moladis-devsim: --dup %u: the transfer has notifications 0..%u\n", s, count - 1);
      return kExitBadInput;
    }
  }

  std::vector<uint8_t> log;
  uint32_t records = 0;
  for (const std::vector<uint8_t>& n : sent) {
    const uint16_t seq = seqOf(n);
    if (opt.drop.count(seq)) continue;
    appendRecord(&log, n);
    ++records;
    if (opt.dup.count(seq)) {
      appendRecord(&log, n);
      ++records;
    }
  }
  uint32_t resent = 0;
  if (opt.resend_dropped && !opt.drop.empty()) {
    // The app found the gaps and asks for each missing run; the answers arrive after the rest.
    const size_t before = rig.ble.notifications.size();
    std::vector<uint32_t> missing(opt.drop.begin(), opt.drop.end());
    for (size_t i = 0; i < missing.size();) {
      size_t j = i;
      while (j + 1 < missing.size() && missing[j + 1] == missing[j] + 1) ++j;
      const core::CommandResult r = rig.resend(slot->header.capture_id,
                                               static_cast<uint16_t>(missing[i]),
                                               static_cast<uint16_t>(missing[j]));
      if (r != core::CommandResult::Ok) {
        fprintf(stderr, "moladis-devsim: RESEND answered %s\n",
                frame_spec::commandResultName(static_cast<uint8_t>(r)));
        return 1;
      }
      rig.drain();
      i = j + 1;
    }
    for (size_t k = before; k < rig.ble.notifications.size(); ++k) {
      appendRecord(&log, rig.ble.notifications[k]);
      ++records;
      ++resent;
    }
  }
  if (!writeFile(opt.out, std::string(log.begin(), log.end()))) {
    fprintf(stderr, "moladis-devsim: cannot write %s\n", opt.out.c_str());
    return 1;
  }

  // The status value a central would read now (state ready, one capture held, this MTU).
  const std::string status_hex = hex(rig.ble.status);
  uint64_t value_bytes = 0;
  for (const auto& n : sent) value_bytes += n.size();
  if (!opt.notifications_out.empty()) {
    // Every notification of the transfer in seq order, so a fake central can answer RESEND.
    std::string json = "{\"capture_id\":" + std::to_string(slot->header.capture_id) +
                       ",\"chunk_bytes\":" + std::to_string(encoder->chunkBytes()) +
                       ",\"crc32\":" + std::to_string(encoder->crc32()) +
                       ",\"mtu\":" + std::to_string(opt.mtu) + ",\"notifications\":[";
    for (uint32_t k = 0; k < count; ++k) {
      std::vector<uint8_t> n(frame_spec::kNotificationBytesMax);
      n.resize(encoder->notification(k, n.data(), n.size()));
      json += (k ? ",\"" : "\"") + hex(n) + "\"";
    }
    json += "],\"status_hex\":\"" + status_hex + "\",\"stream_bytes\":" +
            std::to_string(encoder->streamBytes()) + "}\n";
    if (!writeFile(opt.notifications_out, json)) {
      fprintf(stderr, "moladis-devsim: cannot write %s\n", opt.notifications_out.c_str());
      return 1;
    }
  }

  // Only with --highg, so the single-IMU output stays exactly as before.
  const std::string highg_json =
      opt.highg.empty() ? std::string()
                        : ",\"highg\":\"" + std::string(core::highGKindName(highg_config.kind)) +
                              "\",\"highg_samples\":" +
                              std::to_string(slot->header.hasHighG() ? slot->header.highg.sample_count : 0) +
                              ",\"spec_version\":" + std::to_string(slot->header.spec_version);
  const core::CaptureSummary& sum = slot->summary;
  const char* flag_names[8];
  const uint32_t nflags = core::pipelineFlagNames(sum.flags, flag_names, 8);
  std::string flags = "[";
  for (uint32_t i = 0; i < nflags; ++i) flags += (i ? ",\"" : "\"") + std::string(flag_names[i]) + "\"";
  flags += "]";
  std::string dropped = "[", duplicated = "[";
  for (uint32_t s : opt.drop) dropped += (dropped.size() > 1 ? "," : "") + std::to_string(s);
  for (uint32_t s : opt.dup) duplicated += (duplicated.size() > 1 ? "," : "") + std::to_string(s);
  dropped += "]";
  duplicated += "]";
  printf("{\"bytes\":%llu,\"capture_id\":%u,\"chunk_bytes\":%u,\"clipped_ms\":%.3f,\"crc32\":%u,"
         "\"dropped\":%s,\"duplicated\":%s,\"flags\":%s,\"log_bytes\":%zu,\"log_records\":%u,"
         "\"mtu\":%u,\"notifications\":%u,\"peak_speed_high_mps\":%.4f,\"peak_speed_low_mps\":%.4f,"
         "\"peak_speed_mps\":%.4f,\"peak_time_s\":%.6f,"
         "\"release_height_m\":%.4f,\"resent\":%u,\"samples\":%u,\"saturated_values\":%u,"
         "\"sensor\":\"%s\",\"status_hex\":\"%s\",\"stream_bytes\":%u,\"traj_samples\":%u%s}\n",
         static_cast<unsigned long long>(value_bytes), slot->header.capture_id,
         encoder->chunkBytes(), static_cast<double>(sum.clipped_ms), encoder->crc32(),
         dropped.c_str(), duplicated.c_str(), flags.c_str(), log.size(), records, opt.mtu, count,
         static_cast<double>(sum.peak_speed_high_mps), static_cast<double>(sum.peak_speed_low_mps),
         static_cast<double>(sum.peak_speed_mps), static_cast<double>(sum.peak_time_s),
         static_cast<double>(sum.release_height_m), resent, slot->sample_count, saturated,
         sensor.name, status_hex.c_str(), encoder->streamBytes(), slot->traj_count, highg_json.c_str());
  return 0;
}

// moladis-devsim --continuous SESSION.csv [--sensor lsm9ds1_16g] [--highg adxl375|h3lis331dl]
//     [--timing] [--held-streams DIR [--mtu 247] [--unix-ms N]] [--no-reach-defer]
//
// The device core's continuous mode over a whole session: every sample goes through the
// streaming detector (core/detect.h) as the IMU delivers it; each window it cuts is copied
// into a capture slot as a button capture of those samples would be and run through the
// on-device pipeline (pipelineRun); windows whose peak is under the detector's speed gate are
// dropped as swings. stdout: one JSON line per throw, the fields of `moladis detect` (with
// --highg and "highg_samples": the add-on's samples the window carries).
// --highg: the high-g add-on beside the IMU (as devsim's button mode: the CSV's hx_g,hy_g,hz_g
// at the part's rate); each window carries the add-on's samples of its span, cut from a ring as
// the device's continuous mode cuts them (highg.h HighGRing), and the pipeline fuses them.
// --timing adds host_pipeline_ms to each throw and a last line with host_detect_ns_per_sample
// and host_button_ms, the pipeline on the stream's first 6 s as one forward button capture
// (on `moladis simulate --seed 2` that is firmware/BENCH.md's QEMU throw, whose instruction
// count scales the others: bench/detection.md). Host wall times, the least of 3 runs.
// --timing-ref REF.csv: before each throw's timing, REF's first 6 s are timed the same way as
// a forward capture (host_ref_ms on the throw's line), so the ratio of the two is taken under
// the same load.
// --held-streams DIR: afterwards the same stream goes through the whole device core (Device in
// continuous mode, a session vault of 22 regions on a NOR-flash model, fake IMU/BLE), and what
// it holds after the session is written to DIR, oldest first, as the device produces it:
//   held_NN_ID.log      the session stream of held throw ID, as start_transfer sends it at --mtu:
//                       the capture log of SPEC 5 (u16 LE length + notification value, in order)
//   held_NN_ID.summary  its 20-byte throw summary (SPEC 7.1), as published on `throws`
//   status.bin          the 20-byte status (version 3) after the session
//   held.json           {"mtu", "status_hex", "held": [{"throw_id", "log", "summary",
//                       "summary_hex", "notifications", "crc32", "samples"}...]}
// NN counts from 01 in send order. --unix-ms: set_time before the session (the summaries'
// release_unix_ms; without it 0 = clock never set). A last stdout line {"held_streams": N}.
// Exit status: 0 ok, 2 bad arguments or input.
#include "devsim_continuous.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "capture_csv.h"
#include "device_rig.h"
#include "moladis/core/calibration.h"
#include "moladis/core/detect.h"
#include "moladis/core/highg.h"
#include "moladis/core/pipeline.h"
#include "moladis/frame_spec/throw_summary.h"

namespace moladis {
namespace tools {
namespace {

constexpr int kExitBadInput = 2;
constexpr int kExitDeviceFailed = 1;

std::string hex(const uint8_t* data, size_t len) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (size_t i = 0; i < len; ++i) {
    out += digits[data[i] >> 4];
    out += digits[data[i] & 15];
  }
  return out;
}

bool writeFile(const std::string& path, const std::vector<uint8_t>& bytes) {
  FILE* f = fopen(path.c_str(), "wb");
  if (f == nullptr) return false;
  const bool ok = fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  return fclose(f) == 0 && ok;
}

// The device core over the whole session, then every held throw sent as the app would ask.
int writeHeldStreams(const std::vector<core::ImuReading>& readings, const core::SensorConfig& sensor,
                     const std::string& dir, uint16_t mtu, bool have_unix_ms, uint64_t unix_ms,
                     const CsvCapture& csv, const core::HighGConfig* highg_config) {
  std::unique_ptr<fakes::DeviceRig> rig(new fakes::DeviceRig(sensor));
  std::unique_ptr<fakes::FakeHighG> highg;
  if (highg_config != nullptr) {
    highg.reset(new fakes::FakeHighG(*highg_config, rig->clock));
    rig->device.attachHighG(highg.get());
  }
  rig->attachSessionVault();
  if (rig->setMode(frame_spec::DeviceMode::Continuous) != core::CommandResult::Ok) {
    fprintf(stderr, "moladis-devsim: --held-streams: the device refused continuous mode\n");
    return kExitDeviceFailed;
  }
  if (have_unix_ms) rig->setTime(unix_ms);
  if (highg) replayHighG(csv, rig->clock.now_ms * 1000u, highg.get());  // where stream() starts the IMU
  rig->stream(readings);
  rig->connect(mtu);
  rig->device.poll();
  const std::vector<uint8_t> status = rig->ble.status;
  rig->ble.throws.clear();
  rig->listHeld();
  const std::vector<std::vector<uint8_t>> summaries = rig->ble.throws;
  std::string json = "{\"mtu\": " + std::to_string(mtu) + ", \"status_hex\": \"" + hex(status.data(), status.size()) +
                     "\", \"held\": [";
  for (size_t n = 0; n < summaries.size(); ++n) {
    frame_spec::ThrowSummary t = {};
    if (!frame_spec::throwSummaryDecode(summaries[n].data(), summaries[n].size(), &t).ok()) {
      fprintf(stderr, "moladis-devsim: --held-streams: list_held sent a summary that does not decode\n");
      return kExitDeviceFailed;
    }
    rig->ble.notifications.clear();
    if (rig->startTransfer(t.throw_id) != core::CommandResult::Ok) {
      fprintf(stderr, "moladis-devsim: --held-streams: start_transfer %u refused\n", t.throw_id);
      return kExitDeviceFailed;
    }
    rig->drain();
    std::vector<uint8_t> log;
    for (const std::vector<uint8_t>& v : rig->ble.notifications) {
      log.push_back(static_cast<uint8_t>(v.size()));
      log.push_back(static_cast<uint8_t>(v.size() >> 8));
      log.insert(log.end(), v.begin(), v.end());
    }
    char stem[32];
    snprintf(stem, sizeof stem, "held_%02u_%u", static_cast<unsigned>(n + 1), t.throw_id);
    if (!writeFile(dir + "/" + stem + ".log", log) || !writeFile(dir + "/" + stem + ".summary", summaries[n])) {
      fprintf(stderr, "moladis-devsim: --held-streams: cannot write %s/%s.*\n", dir.c_str(), stem);
      return kExitBadInput;
    }
    const core::CaptureSlot* slot = rig->device.transferSlot();
    json += std::string(n ? ", " : "") + "{\"throw_id\": " + std::to_string(t.throw_id) + ", \"log\": \"" + stem +
            ".log\", \"summary\": \"" + stem + ".summary\", \"summary_hex\": \"" +
            hex(summaries[n].data(), summaries[n].size()) + "\", \"notifications\": " +
            std::to_string(rig->ble.notifications.size()) + ", \"crc32\": " +
            std::to_string(slot != nullptr ? slot->crc32 : 0) + ", \"samples\": " + std::to_string(t.sample_count) + "}";
  }
  json += "]}\n";
  if (!writeFile(dir + "/status.bin", status) ||
      !writeFile(dir + "/held.json", std::vector<uint8_t>(json.begin(), json.end()))) {
    fprintf(stderr, "moladis-devsim: --held-streams: cannot write into %s\n", dir.c_str());
    return kExitBadInput;
  }
  printf("{\"held_streams\": %zu}\n", summaries.size());
  return 0;
}

// The device's add-on ring on the host's heap (the device lends it idle RAM: device_continuous.cpp),
// fed the add-on's readings up to each IMU reading's time, as the device drains them.
struct HighGFeed {
  std::vector<uint8_t> storage = std::vector<uint8_t>(core::kHighGRingBlockBytes * 128);
  core::HighGRing ring;
  std::deque<core::HighGReading> queue;
  explicit HighGFeed(const fakes::FakeHighG& part) : queue(part.queue) {
    ring.attach(storage.data(), static_cast<uint32_t>(storage.size()), nullptr, 0);
  }
  void upTo(uint32_t timestamp_us) {
    while (!queue.empty() && static_cast<int32_t>(queue.front().timestamp_us - timestamp_us) <= 0) {
      ring.push(queue.front());
      queue.pop_front();
    }
  }
};

double nowNs() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec * 1e9 + ts.tv_nsec;
}

}  // namespace

int runContinuous(int argc, char** argv) {
  std::string csv_path, ref_path, held_dir, sensor_name = "lsm9ds1_16g", highg_name;
  bool timing = false;
  core::DetectSettings settings = core::kDefaultDetectSettings;
  uint16_t mtu = 247;
  bool have_unix_ms = false;
  uint64_t unix_ms = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--continuous") {
      if (i + 1 >= argc) {
        fprintf(stderr, "moladis-devsim: --continuous: expected SESSION.csv after it, got nothing\n");
        return kExitBadInput;
      }
      csv_path = argv[++i];
    } else if (a == "--sensor") {
      if (i + 1 >= argc) {
        fprintf(stderr, "moladis-devsim: --sensor: expected a sensor name, got nothing\n");
        return kExitBadInput;
      }
      sensor_name = argv[++i];
    } else if (a == "--timing") {
      timing = true;
    } else if (a == "--no-reach-defer") {
      settings.reach_defer = false;  // round 9's reach cut, as moladis detect --no-reach-defer
    } else if (a == "--highg") {
      const std::string t = i + 1 < argc ? argv[i + 1] : "";
      if (t != "adxl375" && t != "h3lis331dl") {
        fprintf(stderr, "moladis-devsim: --highg: expected adxl375 or h3lis331dl, got '%s'\n", t.c_str());
        return kExitBadInput;
      }
      highg_name = t;
      ++i;
    } else if (a == "--held-streams") {
      if (i + 1 >= argc) {
        fprintf(stderr, "moladis-devsim: --held-streams: expected a directory, got nothing\n");
        return kExitBadInput;
      }
      held_dir = argv[++i];
    } else if (a == "--mtu" || a == "--unix-ms") {
      char* end = nullptr;
      const unsigned long long v = i + 1 < argc ? strtoull(argv[i + 1], &end, 10) : 0;
      if (i + 1 >= argc || end == argv[i + 1] || *end != '\0' || (a == "--mtu" && (v < 23 || v > 517))) {
        fprintf(stderr, "moladis-devsim: %s: expected %s, got '%s'\n", a.c_str(),
                a == "--mtu" ? "an ATT MTU of 23..517" : "milliseconds since 1970", i + 1 < argc ? argv[i + 1] : "");
        return kExitBadInput;
      }
      ++i;
      if (a == "--mtu") {
        mtu = static_cast<uint16_t>(v);
      } else {
        unix_ms = v;
        have_unix_ms = true;
      }
    } else if (a == "--timing-ref") {
      if (i + 1 >= argc) {
        fprintf(stderr, "moladis-devsim: --timing-ref: expected a capture CSV, got nothing\n");
        return kExitBadInput;
      }
      ref_path = argv[++i];
      timing = true;
    } else {
      fprintf(stderr,
              "moladis-devsim: --continuous takes SESSION.csv, --sensor, --highg, --timing, --timing-ref, "
              "--held-streams, --mtu, --unix-ms and --no-reach-defer, got '%s'\n",
              a.c_str());
      return kExitBadInput;
    }
  }
  const core::SensorConfig* known = core::sensorConfigByName(sensor_name.c_str());
  if (known == nullptr) {
    fprintf(stderr, "moladis-devsim: --sensor: expected lsm9ds1_16g, lsm9ds1_8g or bmi270, got '%s'\n",
            sensor_name.c_str());
    return kExitBadInput;
  }
  CsvCapture csv;
  std::string error;
  if (!readCaptureCsv(csv_path, &csv, &error)) {
    fprintf(stderr, "moladis-devsim: %s\n", error.c_str());
    return kExitBadInput;
  }
  core::SensorConfig sensor = *known;
  if (!csv.has_mag) {
    sensor.has_mag = false;
    sensor.mag_range_uT = 0;
    sensor.mag_scale_pT = 0;
  }
  std::vector<core::ImuReading> readings, ref;
  captureToReadings(csv, sensor, &readings);
  if (!ref_path.empty()) {
    CsvCapture ref_csv;
    if (!readCaptureCsv(ref_path, &ref_csv, &error)) {
      fprintf(stderr, "moladis-devsim: --timing-ref: %s\n", error.c_str());
      return kExitBadInput;
    }
    captureToReadings(ref_csv, sensor, &ref);
    if (ref.size() > core::kCaptureSamples) ref.resize(core::kCaptureSamples);
  }

  const core::HighGConfig* highg_config =
      highg_name.empty() ? nullptr : (highg_name == "h3lis331dl" ? &core::kH3lis331dl_400g : &core::kAdxl375_800Hz);
  std::unique_ptr<HighGFeed> feed;
  if (highg_config != nullptr) {
    fakes::FakeClock never;
    fakes::FakeHighG part(*highg_config, never);
    replayHighG(csv, 0, &part);  // captureToReadings' clock starts at the CSV's first row
    feed.reset(new HighGFeed(part));
  }

  // The slot and the scratch are static on the device; here on the heap of the host tool.
  std::unique_ptr<core::CaptureSlot> slot(new core::CaptureSlot());
  std::unique_ptr<core::PipelineScratch> scratch(new core::PipelineScratch());
  std::unique_ptr<core::ThrowDetector> detector(new core::ThrowDetector(settings, sensor));
  const frame_spec::Calibration calibration = core::calibrationIdentity();
  double detect_ns = 0.0;

  const int runs = timing ? 3 : 1;
  // The least of `runs` fills and runs (the fill is the device's copy out of its ring buffer).
  auto timed = [&](const std::vector<core::ImuReading>& from, uint32_t start, uint32_t count, bool reverse) {
    double best_ms = 1e300;
    for (int i = 0; i < runs; ++i) {
      const double t0 = nowNs();
      if (!core::detectFillSlot(sensor, calibration, &from[start], count, reverse, slot.get())) return -1.0;
      slot->highg.reset();
      if (feed && &from == &readings) {
        // The add-on's samples of the window's span, as the device cuts them (device_continuous.cpp).
        const core::ImuReading* r = &from[start];
        const int32_t end_us = static_cast<int32_t>(r[count - 1].timestamp_us - r[0].timestamp_us);
        int32_t clip_us = -1;
        for (uint32_t k = count; k-- > 0 && clip_us < 0;) {
          for (int a = 0; a < 3; ++a) {
            if (r[k].accel[a] >= sensor.accel_clip_counts || r[k].accel[a] <= -sensor.accel_clip_counts) {
              clip_us = static_cast<int32_t>(r[k].timestamp_us - r[0].timestamp_us);
            }
          }
        }
        const uint32_t n = feed->ring.cut(r[0].timestamp_us, core::highGCutEndUs(end_us, clip_us), &slot->highg);
        if (n > 0) {
          core::highGHeaderFill(*highg_config, n, &slot->header);
          if (reverse) slot->highg.reversed(end_us);  // the pipeline runs from the closing still
        }
      }
      core::pipelineRun(*slot, *scratch);
      const double ms = (nowNs() - t0) * 1e-6;
      if (ms < best_ms) best_ms = ms;
    }
    return best_ms;
  };
  auto process = [&](const core::DetectWindow& w) {
    const uint32_t count = w.end - w.start + 1;
    const bool reverse = !w.has_opening_still;
    const double ref_ms = ref.empty() ? -1.0 : timed(ref, 0, static_cast<uint32_t>(ref.size()), false);
    const double pipeline_ms = timed(readings, w.start, count, reverse);
    if (pipeline_ms < 0) return;
    const core::CaptureSummary& s = slot->summary;
    if (!core::detectAccepts(core::kDefaultDetectSettings, s)) return;
    uint32_t release = w.start + (reverse ? count - 1 - s.peak_index : s.peak_index);
    if (core::detectOpenEnd(s)) {  // a still missing at an end: the release from the turn (detect.h)
      const uint32_t whip = core::detectWhipPeak(readings.data(), w.core_start, w.core_end, settings.turn_box_n);
      release = core::detectWhipRelease(settings, whip, release, w.start, w.end);
    }
    const char* names[8];
    const uint32_t nflags = core::pipelineFlagNames(s.flags, names, 8);
    std::string flags;
    for (uint32_t i = 0; i < nflags; ++i) flags += (i ? ",\"" : "\"") + std::string(names[i]) + "\"";
    printf("{\"start_s\": %.6f, \"end_s\": %.6f, \"release_s\": %.6f, \"peak_speed_mps\": %.4f, "
           "\"peak_speed_low_mps\": %.4f, \"peak_speed_high_mps\": %.4f, \"samples\": %u, \"reversed\": %s, "
           "\"flags\": [%s]",
           csv.time_s[w.start], csv.time_s[w.end], csv.time_s[release],
           static_cast<double>(s.peak_speed_mps), static_cast<double>(s.peak_speed_low_mps),
           static_cast<double>(s.peak_speed_high_mps), count, reverse ? "true" : "false", flags.c_str());
    if (feed) printf(", \"highg_samples\": %u", slot->header.hasHighG() ? slot->header.highg.sample_count : 0u);
    if (timing) printf(", \"host_pipeline_ms\": %.3f", pipeline_ms);
    if (ref_ms >= 0) printf(", \"host_ref_ms\": %.3f", ref_ms);
    printf("}\n");
  };

  core::DetectWindow w;
  for (const core::ImuReading& r : readings) {
    const double t0 = nowNs();
    if (feed) feed->upTo(r.timestamp_us);
    const bool cut = detector->push(r, &w);
    detect_ns += nowNs() - t0;
    // A reach candidate (reach_defer) is no throw yet: the window that replaces it, or it again
    // (from_candidate), comes later; this tool holds every reading, so nothing is copied aside.
    if (cut && !w.candidate) process(w);
  }
  if (detector->finish(&w)) process(w);
  if (timing && !readings.empty()) {
    const uint32_t button = readings.size() < core::kCaptureSamples ? static_cast<uint32_t>(readings.size())
                                                                     : core::kCaptureSamples;
    const double button_ms = timed(readings, 0, button, false);
    printf("{\"samples\": %zu, \"host_detect_ns_per_sample\": %.1f, \"host_button_ms\": %.3f, "
           "\"button_samples\": %u, \"button_peak_speed_mps\": %.4f}\n",
           readings.size(), detect_ns / static_cast<double>(readings.size()), button_ms, button,
           static_cast<double>(slot->summary.peak_speed_mps));
  }
  if (!held_dir.empty()) return writeHeldStreams(readings, sensor, held_dir, mtu, have_unix_ms, unix_ms, csv, highg_config);
  return 0;
}

}  // namespace tools
}  // namespace moladis

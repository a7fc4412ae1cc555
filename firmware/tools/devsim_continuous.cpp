// moladis-devsim --continuous SESSION.csv [--sensor lsm9ds1_16g] [--timing]
//
// The device core's continuous mode over a whole session: every sample goes through the
// streaming detector (core/detect.h) as the IMU delivers it; each window it cuts is copied
// into a capture slot as a button capture of those samples would be and run through the
// on-device pipeline (pipelineRun); windows whose peak is under the detector's speed gate are
// dropped as swings. stdout: one JSON line per throw, the fields of `moladis detect`.
// --timing adds host_pipeline_ms to each throw and a last line with host_detect_ns_per_sample
// and host_button_ms, the pipeline on the stream's first 6 s as one forward button capture
// (on `moladis simulate --seed 2` that is firmware/BENCH.md's QEMU throw, whose instruction
// count scales the others: bench/detection.md). Host wall times, the least of 3 runs.
// --timing-ref REF.csv: before each throw's timing, REF's first 6 s are timed the same way as
// a forward capture (host_ref_ms on the throw's line), so the ratio of the two is taken under
// the same load.
// Exit status: 0 ok, 2 bad arguments or input.
#include "devsim_continuous.h"

#include <stdio.h>
#include <string.h>
#include <time.h>

#include <memory>
#include <string>
#include <vector>

#include "capture_csv.h"
#include "moladis/core/calibration.h"
#include "moladis/core/detect.h"
#include "moladis/core/pipeline.h"

namespace moladis {
namespace tools {
namespace {

constexpr int kExitBadInput = 2;

double nowNs() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec * 1e9 + ts.tv_nsec;
}

}  // namespace

int runContinuous(int argc, char** argv) {
  std::string csv_path, ref_path, sensor_name = "lsm9ds1_16g";
  bool timing = false;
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
    } else if (a == "--timing-ref") {
      if (i + 1 >= argc) {
        fprintf(stderr, "moladis-devsim: --timing-ref: expected a capture CSV, got nothing\n");
        return kExitBadInput;
      }
      ref_path = argv[++i];
      timing = true;
    } else {
      fprintf(stderr, "moladis-devsim: --continuous takes SESSION.csv, --sensor, --timing and --timing-ref, got '%s'\n",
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

  // The slot and the scratch are static on the device; here on the heap of the host tool.
  std::unique_ptr<core::CaptureSlot> slot(new core::CaptureSlot());
  std::unique_ptr<core::PipelineScratch> scratch(new core::PipelineScratch());
  std::unique_ptr<core::ThrowDetector> detector(new core::ThrowDetector(core::kDefaultDetectSettings, sensor));
  const frame_spec::Calibration calibration = core::calibrationIdentity();
  double detect_ns = 0.0;

  const int runs = timing ? 3 : 1;
  // The least of `runs` fills and runs (the fill is the device's copy out of its ring buffer).
  auto timed = [&](const std::vector<core::ImuReading>& from, uint32_t start, uint32_t count, bool reverse) {
    double best_ms = 1e300;
    for (int i = 0; i < runs; ++i) {
      const double t0 = nowNs();
      if (!core::detectFillSlot(sensor, calibration, &from[start], count, reverse, slot.get())) return -1.0;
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
    if (!(s.peak_speed_mps >= core::kDefaultDetectSettings.min_peak_speed_mps)) return;
    const uint32_t release = w.start + (reverse ? count - 1 - s.peak_index : s.peak_index);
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
    if (timing) printf(", \"host_pipeline_ms\": %.3f", pipeline_ms);
    if (ref_ms >= 0) printf(", \"host_ref_ms\": %.3f", ref_ms);
    printf("}\n");
  };

  core::DetectWindow w;
  for (const core::ImuReading& r : readings) {
    const double t0 = nowNs();
    const bool cut = detector->push(r, &w);
    detect_ns += nowNs() - t0;
    if (cut) process(w);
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
  return 0;
}

}  // namespace tools
}  // namespace moladis

// The high-g add-on in continuous mode (device_continuous.cpp, highg.h HighGRing): a session
// from our own generator with the add-on's columns (`--sensor lsm9ds1_16g+adxl375`: the
// simulator's add-on during throws, with its own mounting, errors and lever arm) replayed
// through a Device with the fake add-on at 800 Hz. Each kept throw must carry the add-on's
// samples of its own window (checked against the part's readings themselves, not against the
// ring), in measured order also when the window is end-anchored; the device's pipeline must fuse
// them (the summary's interval narrow where the same throws without the add-on get a wide one);
// the vault must keep them (the held stream rebuilt from flash equals the one sent at once) and
// still hold >= 20 such throws through a power cut at every step of a put.
// The server's side of the same streams: bench/tests/test_held_streams_highg.py.
// Needs the venv and the bench package (make setup), as the other continuous cross-checks.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <string.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "capture_csv.h"
#include "device_rig.h"
#include "devsim_continuous.h"
#include "moladis/core/session_vault.h"
#include "moladis/frame_spec/throw_summary.h"
#include "shell_support.h"
#include "test_support.h"

namespace moladis {
namespace {

using core::CommandResult;
using fakes::DeviceRig;

const std::string kRepo = MOLADIS_REPO_ROOT;
const std::string kPython = kRepo + "/.venv/bin/python";
const std::string kDevsim = MOLADIS_DEVSIM;
constexpr uint64_t kUnixMs = 1798000000000ull;

using testing::number;
using testing::run;

struct Line {
  double start_s, end_s, peak, low, high;
  uint32_t samples, highg_samples;
  bool reversed, clipped;
  std::string text;
};

std::vector<Line> linesOf(const std::string& out) {
  std::vector<Line> lines;
  std::istringstream in(out);
  std::string l;
  while (std::getline(in, l)) {
    if (l.find("\"start_s\"") == std::string::npos) continue;
    lines.push_back(Line{number(l, "start_s"), number(l, "end_s"), number(l, "peak_speed_mps"),
                         number(l, "peak_speed_low_mps"), number(l, "peak_speed_high_mps"),
                         static_cast<uint32_t>(number(l, "samples")),
                         l.find("\"highg_samples\"") == std::string::npos ? 0u
                                                                           : static_cast<uint32_t>(number(l, "highg_samples")),
                         l.find("\"reversed\": true") != std::string::npos,
                         l.find("accel_clipped") != std::string::npos, l});
  }
  return lines;
}

frame_spec::ThrowSummary summaryOf(const std::vector<uint8_t>& value) {
  frame_spec::ThrowSummary t = {};
  EXPECT_TRUE(frame_spec::throwSummaryDecode(value.data(), value.size(), &t).ok());
  return t;
}

struct Session {
  core::SensorConfig sensor;
  tools::CsvCapture csv;
  std::vector<core::ImuReading> readings;
  std::vector<Line> with_addon;  // devsim --continuous --highg adxl375
  std::vector<Line> imu_only;    // devsim --continuous, the same CSV
};

class DeviceContinuousHighG : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    session_ = new Session();
    struct stat st;
    ASSERT_EQ(stat(kPython.c_str(), &st), 0) << "the session generator is needed: expected " << kPython
                                              << " (make setup), found nothing";
    char tmpl[] = "/tmp/moladis-continuous-highg-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    std::string out;
    const std::string gen = "cd '" + kRepo + "' && PYTHONPATH=bench '" + kPython +
                            "' -m moladis_bench.sessions.own --seed 21 --minutes 4 --throws 4 --hand right "
                            "--sensor lsm9ds1_16g+adxl375 --out '" + dir_ + "' 2>&1";
    ASSERT_EQ(run(gen, &out), 0) << gen << "\n" << out;
    csv_path_ = dir_ + "/own_seed21.csv";
    std::string error;
    ASSERT_TRUE(tools::readCaptureCsv(csv_path_, &session_->csv, &error)) << error;
    ASSERT_TRUE(session_->csv.has_highg) << "the generator wrote no hx_g,hy_g,hz_g columns";
    session_->sensor = core::kLsm9ds1_16g;
    session_->sensor.has_mag = false;
    session_->sensor.mag_range_uT = 0;
    session_->sensor.mag_scale_pT = 0;
    tools::captureToReadings(session_->csv, session_->sensor, &session_->readings);
    ASSERT_EQ(run("'" + kDevsim + "' --continuous '" + csv_path_ + "' --highg adxl375 2>&1", &out), 0) << out;
    session_->with_addon = linesOf(out);
    ASSERT_EQ(run("'" + kDevsim + "' --continuous '" + csv_path_ + "' 2>&1", &out), 0) << out;
    session_->imu_only = linesOf(out);
    ASSERT_GE(session_->with_addon.size(), 3u) << "devsim found too few throws to test with";
  }
  static void TearDownTestSuite() {
    std::string ignored;
    if (!dir_.empty()) run("rm -rf '" + dir_ + "'", &ignored);
    delete session_;
    session_ = nullptr;
  }
  void SetUp() override { ASSERT_NE(session_, nullptr); }

  // A device in continuous mode with the fake add-on (the CSV's add-on columns at 800 Hz),
  // the whole session streamed through it. `part` keeps a copy of every reading it delivered.
  std::unique_ptr<DeviceRig> streamedRig(std::vector<core::HighGReading>* part_readings,
                                         uint8_t regions = core::kSessionVaultRegions,
                                         fakes::NorFlash* flash = nullptr) {
    std::unique_ptr<DeviceRig> rig(new DeviceRig(session_->sensor));
    part_.reset(new fakes::FakeHighG(core::kAdxl375_800Hz, rig->clock));
    rig->device.attachHighG(part_.get());
    rig->attachSessionVault(regions, flash);
    EXPECT_EQ(rig->setMode(frame_spec::DeviceMode::Continuous), CommandResult::Ok);
    EXPECT_EQ(rig->setTime(kUnixMs), CommandResult::Ok);
    start_us_ = rig->clock.now_ms * 1000u;
    tools::replayHighG(session_->csv, start_us_, part_.get());
    if (part_readings != nullptr) part_readings->assign(part_->queue.begin(), part_->queue.end());
    rig->stream(session_->readings);
    return rig;
  }

  static std::unique_ptr<testing::Decoded> transfer(DeviceRig& rig, uint16_t id) {
    rig.ble.notifications.clear();
    EXPECT_EQ(rig.startTransfer(id), CommandResult::Ok) << "start_transfer " << id;
    rig.drain();
    std::unique_ptr<testing::Decoded> d = testing::decodeLog(testing::logOf(rig.ble.notifications));
    EXPECT_TRUE(d->result.error.ok()) << testing::errorName(d->result);
    return d;
  }

  static Session* session_;
  static std::string dir_, csv_path_;
  std::unique_ptr<fakes::FakeHighG> part_;
  uint32_t start_us_ = 0;
};

Session* DeviceContinuousHighG::session_ = nullptr;
std::string DeviceContinuousHighG::dir_;
std::string DeviceContinuousHighG::csv_path_;

TEST_F(DeviceContinuousHighG, KeptThrowsCarryTheAddOnOfTheirWindowAndTheDeviceFusesIt) {
  std::vector<core::HighGReading> part;
  std::unique_ptr<DeviceRig> rig = streamedRig(&part);
  const std::vector<Line>& lines = session_->with_addon;
  ASSERT_EQ(rig->ble.throws.size(), lines.size()) << "one summary per throw devsim --highg prints";
  ASSERT_EQ(session_->imu_only.size(), lines.size()) << "the add-on changes which windows are kept";
  rig->connect(247);
  int clipped = 0, reversed_clipped = 0;
  for (size_t i = 0; i < lines.size(); ++i) {
    const Line& line = lines[i];
    const Line& plain = session_->imu_only[i];
    const frame_spec::ThrowSummary t = summaryOf(rig->ble.throws[i]);
    EXPECT_NEAR(t.peak_speed_cmps, line.peak * 100.0, 1.0) << line.text;
    ASSERT_NE(t.peak_speed_low_cmps, frame_spec::kNoSpeed) << "an interval: " << line.text;
    EXPECT_NEAR(t.peak_speed_low_cmps, line.low * 100.0, 1.0) << line.text;
    EXPECT_NEAR(t.peak_speed_high_cmps, line.high * 100.0, 1.0) << line.text;
    EXPECT_GT(line.highg_samples, 0u) << line.text;

    // The stream carries the add-on: spec_version 2, its samples in measured order.
    std::unique_ptr<testing::Decoded> d = transfer(*rig, t.throw_id);
    ASSERT_TRUE(d->header.hasHighG()) << "held throw " << t.throw_id << " went out without the add-on";
    ASSERT_EQ(d->highg.size(), line.highg_samples) << line.text;
    ASSERT_LE(d->highg.size(), core::kHighGWindowSamples);
    EXPECT_EQ(d->header.isEndAnchored(), line.reversed) << line.text;
    // Each sample against the part's own readings: the mean of those within 2.5 ms of its time
    // (the 4 readings of its 5 ms bin at 800 Hz), on the window's clock (raw sample 0 = 0).
    const uint32_t window0_us = start_us_ + static_cast<uint32_t>(llround((line.start_s - session_->csv.time_s[0]) * 1e6));
    double window_us = 0;
    for (size_t k = 1; k < d->raw.size(); ++k) window_us += d->raw[k].dt_us;
    size_t checked = 0;
    double first_t = 0, last_t = 0;
    for (size_t k = 0; k < d->highg.size(); ++k) {
      const double t_us = d->highg_t_us[k / core::kHighGPerFrame] + (k % core::kHighGPerFrame) * 5000.0;
      if (k == 0) first_t = t_us;
      last_t = t_us;
      double sum[3] = {0, 0, 0};
      int n = 0;
      const uint32_t from_us = window0_us + static_cast<uint32_t>(static_cast<int32_t>(t_us) - 2600);
      auto it = std::lower_bound(part.begin(), part.end(), from_us,
                                 [](const core::HighGReading& r, uint32_t v) { return r.timestamp_us < v; });
      for (; it != part.end() && static_cast<int32_t>(it->timestamp_us - from_us) < 5200; ++it) {
        const core::HighGReading& r = *it;
        const double rt = static_cast<double>(static_cast<int32_t>(r.timestamp_us - window0_us));
        if (std::fabs(rt - t_us) >= 2500.0) continue;
        for (int a = 0; a < 3; ++a) sum[a] += r.accel[a];
        ++n;
      }
      ASSERT_EQ(n, 4) << "add-on sample " << k << " of throw " << t.throw_id << " at " << t_us << " us";
      for (int a = 0; a < 3; ++a) {
        ASSERT_NEAR(d->highg[k].accel[a], sum[a] / n, 1.0) << "sample " << k << " axis " << a << " of throw " << t.throw_id;
      }
      ++checked;
    }
    EXPECT_EQ(checked, d->highg.size());
    // Its span: from the window's start (or 4.8 s before its end) to its end, or 1.5 s past
    // the IMU's last clip.
    EXPECT_GE(first_t, 0.0) << line.text;
    EXPECT_LE(last_t, window_us) << line.text;
    EXPECT_TRUE(first_t < 5000.0 || d->highg.size() == core::kHighGWindowSamples) << first_t << " " << line.text;
    if (!plain.clipped) continue;
    // Clipped: fused, the interval a few percent where the IMU alone gives a wide one.
    ++clipped;
    if (line.reversed) ++reversed_clipped;
    // The device's own summary (not devsim's line) against the IMU alone.
    const double peak = t.peak_speed_cmps / 100.0, low = t.peak_speed_low_cmps / 100.0,
                 high = t.peak_speed_high_cmps / 100.0;
    const double width = (high - low) / peak, plain_width = (plain.high - plain.low) / plain.peak;
    printf("throw %u%s: IMU alone %.2f [%.2f, %.2f] (%.1f %%), the device with the add-on %.2f [%.2f, %.2f] "
           "(%.1f %%), %zu add-on samples\n",
           t.throw_id, line.reversed ? " (end-anchored)" : "", plain.peak, plain.low, plain.high, 100 * plain_width,
           peak, low, high, 100 * width, d->highg.size());
    EXPECT_EQ(line.text.find("accel_clipped"), std::string::npos) << "fused: no clip reconstruction " << line.text;
    EXPECT_LT(width, 0.08) << line.text;
    EXPECT_LT(width, plain_width / 3) << line.text;
  }
  EXPECT_GE(clipped, 1) << "the session must have a clipped throw to show the fusion";
  printf("%d clipped throws, %d of them end-anchored\n", clipped, reversed_clipped);
  // The vault keeps the add-on: throw 1 loaded back from flash (evicted by the later ones)
  // streams as it did when it was kept.
  const frame_spec::ThrowSummary first = summaryOf(rig->ble.throws[0]);
  std::unique_ptr<testing::Decoded> again = transfer(*rig, first.throw_id);
  ASSERT_TRUE(again->header.hasHighG());
  EXPECT_EQ(again->highg.size(), lines[0].highg_samples);
}

// The vault with the add-on's bytes: the largest throw of the session (IMU and add-on samples as
// the device stored them) put 21 times into a 22-region vault, then a 22nd put cut by a power
// loss at every one of its flash steps. After each cut the 21 are held and load back bit for
// bit, add-on included; the 22nd is whole or absent. Prints the record's bytes.
TEST_F(DeviceContinuousHighG, APowerCutDuringAPutWithTheAddOnKeepsTwentyOneThrowsAndTheirAddOn) {
  std::unique_ptr<DeviceRig> rig = streamedRig(nullptr);
  ASSERT_NE(rig->session_flash, nullptr);
  fakes::NorFlash kept_flash = *rig->session_flash;  // what the device wrote, mounted again
  std::unique_ptr<core::SessionVault> kept_vault(new core::SessionVault(kept_flash, core::kSessionVaultRegions));
  kept_vault->mount();
  core::SessionVault* kept = kept_vault.get();
  uint16_t ids[core::kSessionVaultRegionsMax];
  const uint8_t held = kept->listOldestFirst(ids, core::kSessionVaultRegionsMax);
  ASSERT_GE(held, 3u);
  // The largest record.
  uint16_t largest = ids[0];
  uint32_t largest_bytes = 0;
  for (uint8_t i = 0; i < held; ++i) {
    core::VaultThrowInfo info = {};
    ASSERT_TRUE(kept->info(ids[i], &info));
    if (info.stored_bytes > largest_bytes) {
      largest_bytes = info.stored_bytes;
      largest = ids[i];
    }
  }
  std::unique_ptr<core::CaptureSlot> slot(new core::CaptureSlot());
  std::unique_ptr<core::PipelineScratch> scratch(new core::PipelineScratch());
  uint8_t* staging = reinterpret_cast<uint8_t*>(scratch.get());
  ASSERT_TRUE(kept->load(largest, &slot->header, &slot->summary, slot->raw, core::kCaptureSamples, staging,
                         sizeof *scratch, &slot->highg));
  ASSERT_TRUE(slot->header.hasHighG());
  const uint32_t n = slot->header.sample_count;
  const std::vector<frame_spec::HighGSample> addon(slot->highg.samples(), slot->highg.samples() + slot->highg.count());
  int32_t frame0_us = 0;
  ASSERT_TRUE(slot->highg.frameTime(0, &frame0_us));
  // The same record without the add-on, for its share of the bytes.
  fakes::NorFlash plain_flash(1, core::kSessionVaultRegionBytes);
  core::SessionVault plain(plain_flash, 1);
  plain.mount();
  frame_spec::SessionHeader imu_only = slot->header;
  imu_only.spec_version = 1;
  ASSERT_EQ(plain.put(1, imu_only, slot->summary, slot->raw, n, staging, sizeof *scratch), core::VaultPut::Ok);
  core::VaultThrowInfo plain_info = {};
  plain.info(1, &plain_info);
  printf("largest record with the add-on: %u B of a %u B region (%u IMU samples, %u add-on samples); without "
         "the add-on %u B: the add-on's window costs %u B\n",
         largest_bytes, core::kSessionVaultRegionBytes, n, slot->highg.count(), plain_info.stored_bytes,
         largest_bytes - plain_info.stored_bytes);
  EXPECT_LE(largest_bytes, core::kSessionVaultRegionBytes);
  EXPECT_GT(largest_bytes, plain_info.stored_bytes) << "the add-on's bytes are in the record";

  auto put = [&](core::SessionVault& v, uint16_t id) {
    return v.put(id, slot->header, slot->summary, slot->raw, n, staging, sizeof *scratch, core::VaultThrowMeta{},
                 &slot->highg);
  };
  auto checkHeld = [&](core::SessionVault& v, uint16_t id) {
    std::unique_ptr<core::CaptureSlot> back(new core::CaptureSlot());
    std::unique_ptr<core::PipelineScratch> s2(new core::PipelineScratch());
    ASSERT_TRUE(v.load(id, &back->header, &back->summary, back->raw, core::kCaptureSamples,
                       reinterpret_cast<uint8_t*>(s2.get()), sizeof *s2, &back->highg))
        << "throw " << id;
    ASSERT_EQ(back->highg.count(), addon.size()) << "throw " << id;
    for (size_t k = 0; k < addon.size(); ++k) {
      frame_spec::HighGSample got = {};
      back->highg.sample(static_cast<uint32_t>(k), &got);
      ASSERT_EQ(memcmp(&got, &addon[k], sizeof got), 0) << "add-on sample " << k << " of throw " << id;
    }
    int32_t t0 = 0;
    back->highg.frameTime(0, &t0);
    EXPECT_EQ(t0, frame0_us);
    EXPECT_EQ(memcmp(back->raw, slot->raw, n * sizeof(core::PackedSample)), 0) << "IMU samples of throw " << id;
  };
  fakes::NorFlash base(core::kSessionVaultRegions, core::kSessionVaultRegionBytes);
  {
    core::SessionVault v(base, core::kSessionVaultRegions);
    v.mount();
    for (uint16_t id = 1; id <= 21; ++id) ASSERT_EQ(put(v, id), core::VaultPut::Ok) << id;
  }
  long steps = 0;
  {
    fakes::NorFlash probe = base;
    core::SessionVault v(probe, core::kSessionVaultRegions);
    v.mount();
    const long before = probe.steps;
    ASSERT_EQ(put(v, 22), core::VaultPut::Ok);
    steps = probe.steps - before;
  }
  ASSERT_GT(steps, 3) << "an erase, the body blocks, the head";
  for (long cut = 0; cut <= steps; ++cut) {
    fakes::NorFlash flash = base;
    {
      core::SessionVault v(flash, core::kSessionVaultRegions);
      v.mount();
      flash.cut_at = flash.steps + cut;
      put(v, 22);
    }
    flash.powerOn();
    core::SessionVault after(flash, core::kSessionVaultRegions);
    const uint8_t now_held = after.mount();
    ASSERT_GE(now_held, 21u) << "cut at step " << cut;
    ASSERT_LE(now_held, 22u);
    for (uint16_t id = 1; id <= 21; ++id) checkHeld(after, id);
    if (now_held == 22) {
      checkHeld(after, 22);
    }
    if (cut == steps) {
      EXPECT_EQ(now_held, 22u) << "no cut: the 22nd is kept";
    }
  }
  printf("power cut at each of %ld flash steps of a put with the add-on: 21 throws held and whole after every one\n",
         steps);
}

}  // namespace
}  // namespace moladis

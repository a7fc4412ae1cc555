// Continuous mode through the whole device (device_continuous.cpp): a session from our own
// generator (bench/moladis_bench/sessions/own, the CSV it writes replayed through the fake IMU at
// its own times) goes into a Device with fake ports and a session vault on a NOR-flash model.
// Every throw `moladis-devsim --continuous` finds in the same CSV must be held, with a detected
// summary carrying its peak; transfers and ACKs free the vault oldest first; a full vault
// refuses and says so; a power loss in the middle of a put keeps every throw already held.
// Needs the venv and the bench package (make setup), as the detector cross-check does.
#include <gtest/gtest.h>
#include <stdio.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "capture_csv.h"
#include "device_rig.h"
#include "moladis/frame_spec/status.h"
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
constexpr uint64_t kUnixMs = 1798000000000ull;  // set_time at the start of the session

using testing::number;
using testing::run;

// One throw as `moladis-devsim --continuous` printed it.
struct DevsimThrow {
  double start_s, end_s, release_s, peak_mps;
  uint32_t samples;
  bool reversed;
  std::string line;
};

struct Session {
  core::SensorConfig sensor;
  tools::CsvCapture csv;
  std::vector<core::ImuReading> readings;
  std::vector<DevsimThrow> throws;
};

frame_spec::DeviceStatus statusOf(const DeviceRig& rig) {
  frame_spec::DeviceStatus st = {};
  const frame_spec::FrameError e = frame_spec::statusDecode(rig.ble.status.data(), rig.ble.status.size(), &st);
  EXPECT_TRUE(e.ok()) << frame_spec::frameResultName(e.result);
  return st;
}

frame_spec::ThrowSummary summaryOf(const std::vector<uint8_t>& value) {
  frame_spec::ThrowSummary t = {};
  const frame_spec::FrameError e = frame_spec::throwSummaryDecode(value.data(), value.size(), &t);
  EXPECT_TRUE(e.ok()) << "a throws value of " << value.size() << " bytes: " << frame_spec::frameResultName(e.result);
  return t;
}

class DeviceContinuousCrosscheck : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    session_ = new Session();
    struct stat st;
    ASSERT_EQ(stat(kPython.c_str(), &st), 0)
        << "the session generator is needed: expected " << kPython << " (make setup), found nothing";
    char tmpl[] = "/tmp/moladis-device-continuous-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    std::string out;
    const std::string gen = "cd '" + kRepo + "' && PYTHONPATH=bench '" + kPython +
                            "' -m moladis_bench.sessions.own --seed 21 --minutes 4 --throws 4 --hand right --out '" +
                            dir_ + "' 2>&1";
    ASSERT_EQ(run(gen, &out), 0) << gen << "\n" << out;
    const std::string csv = dir_ + "/own_seed21.csv";
    std::string error;
    ASSERT_TRUE(tools::readCaptureCsv(csv, &session_->csv, &error)) << error;
    session_->sensor = core::kLsm9ds1_16g;
    if (!session_->csv.has_mag) {
      // As devsim --continuous reads such a CSV.
      session_->sensor.has_mag = false;
      session_->sensor.mag_range_uT = 0;
      session_->sensor.mag_scale_pT = 0;
    }
    tools::captureToReadings(session_->csv, session_->sensor, &session_->readings);
    ASSERT_EQ(run("'" + kDevsim + "' --continuous '" + csv + "' 2>&1", &out), 0) << out;
    std::istringstream in(out);
    std::string line;
    while (std::getline(in, line)) {
      if (line.find("\"start_s\"") == std::string::npos) continue;
      session_->throws.push_back(DevsimThrow{number(line, "start_s"), number(line, "end_s"), number(line, "release_s"),
                                             number(line, "peak_speed_mps"),
                                             static_cast<uint32_t>(number(line, "samples")),
                                             line.find("\"reversed\": true") != std::string::npos, line});
    }
    ASSERT_GE(session_->throws.size(), 3u) << "devsim found too few throws to test with:\n" << out;
  }
  static void TearDownTestSuite() {
    std::string ignored;
    if (!dir_.empty()) run("rm -rf '" + dir_ + "'", &ignored);
    delete session_;
    session_ = nullptr;
  }

  void SetUp() override {
    ASSERT_NE(session_, nullptr);
    ASSERT_FALSE(session_->throws.empty()) << "the suite's session was not generated";
  }

  // A device in continuous mode with a vault of `regions`, the clock set; the session streamed
  // unless `stream` is false.
  std::unique_ptr<DeviceRig> continuousRig(uint8_t regions = core::kSessionVaultRegions, fakes::NorFlash* flash = nullptr) {
    std::unique_ptr<DeviceRig> rig(new DeviceRig(session_->sensor));
    rig->attachSessionVault(regions, flash);
    EXPECT_EQ(rig->setMode(frame_spec::DeviceMode::Continuous), CommandResult::Ok);
    EXPECT_EQ(rig->setTime(kUnixMs), CommandResult::Ok);
    session_start_ms_ = rig->clock.now_ms;
    return rig;
  }

  // The window's samples as the CSV gives them, in measured order (SPEC 4.7: an end-anchored
  // window goes out forward too).
  static std::vector<frame_spec::RawSample> expectedWindow(const DevsimThrow& t) {
    const std::vector<double>& time = session_->csv.time_s;
    const size_t first = static_cast<size_t>(std::lower_bound(time.begin(), time.end(), t.start_s - 1e-7) - time.begin());
    std::vector<frame_spec::RawSample> out;
    for (size_t i = first; i < first + t.samples && i < session_->readings.size(); ++i) {
      const core::ImuReading& r = session_->readings[i];
      frame_spec::RawSample s = {};
      s.dt_us = static_cast<uint16_t>(i == first ? 0 : r.timestamp_us - session_->readings[i - 1].timestamp_us);
      for (int a = 0; a < 3; ++a) {
        s.accel[a] = r.accel[a];
        s.gyro[a] = r.gyro[a];
        s.mag[a] = session_->sensor.has_mag ? r.mag[a] : 0;
      }
      out.push_back(s);
    }
    return out;
  }

  // start_transfer(id) at MTU 247, everything sent, decoded as the browser would.
  static std::unique_ptr<testing::Decoded> transfer(DeviceRig& rig, uint16_t id) {
    rig.ble.notifications.clear();
    EXPECT_EQ(rig.startTransfer(id), CommandResult::Ok) << "start_transfer " << id;
    rig.drain();
    std::unique_ptr<testing::Decoded> d = testing::decodeLog(testing::logOf(rig.ble.notifications));
    EXPECT_TRUE(d->result.error.ok()) << testing::errorName(d->result);
    return d;
  }

  static Session* session_;
  static std::string dir_;
  uint32_t session_start_ms_ = 0;
};

Session* DeviceContinuousCrosscheck::session_ = nullptr;
std::string DeviceContinuousCrosscheck::dir_;

TEST_F(DeviceContinuousCrosscheck, EveryThrowDevsimFindsIsHeldWithADetectedSummaryOfTheSamePeak) {
  std::unique_ptr<DeviceRig> rig = continuousRig();
  rig->stream(session_->readings);
  const std::vector<DevsimThrow>& expected = session_->throws;
  ASSERT_EQ(rig->ble.throws.size(), expected.size()) << "one summary published per throw devsim prints";
  EXPECT_EQ(rig->device.throwsKept(), expected.size());
  EXPECT_EQ(rig->vault()->held(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) {
    const frame_spec::ThrowSummary t = summaryOf(rig->ble.throws[i]);
    EXPECT_TRUE(t.detected) << i;
    EXPECT_EQ(t.throw_id, i + 1) << "ids in the order the throws were kept";
    EXPECT_NEAR(t.peak_speed_cmps, expected[i].peak_mps * 100.0, 1.0) << expected[i].line;
    EXPECT_EQ(t.sample_count, expected[i].samples) << expected[i].line;
    // The release in wall time: set_time's clock plus the session time devsim prints (the
    // window's start is taken from the poll that cut it, up to one 5 ms poll late).
    const double release_ms = static_cast<double>(kUnixMs) + (expected[i].release_s * 1000.0);
    EXPECT_NEAR(static_cast<double>(t.release_unix_ms), release_ms, 12.0) << expected[i].line;
  }
  rig->device.poll();
  const frame_spec::DeviceStatus st = statusOf(*rig);
  EXPECT_EQ(st.captures_held, expected.size());
  EXPECT_EQ(st.oldest_capture_id, 1);
  EXPECT_NE(st.vault_flags & frame_spec::spec::kVaultFlagContinuous, 0);
  EXPECT_EQ(st.vault_flags & (frame_spec::spec::kVaultFlagFull | frame_spec::spec::kVaultFlagStorageError), 0);
  EXPECT_EQ(st.vault_capacity, core::kSessionVaultRegions);
  // list_held: the same values again, oldest first, from the vault.
  const std::vector<std::vector<uint8_t>> published = rig->ble.throws;
  rig->ble.throws.clear();
  EXPECT_EQ(rig->listHeld(), CommandResult::Ok);
  EXPECT_EQ(rig->ble.throws, published);
  EXPECT_EQ(rig->device.sampler()->gaps(), 0u) << "the fake IMU delivers every sample";
}

TEST_F(DeviceContinuousCrosscheck, TransfersSendTheHeldWindowsOldestFirstAndTheRightAckFreesThem) {
  std::unique_ptr<DeviceRig> rig = continuousRig();
  rig->stream(session_->readings);
  const std::vector<DevsimThrow>& expected = session_->throws;
  ASSERT_EQ(rig->vault()->held(), expected.size());
  rig->connect(247);
  // The oldest is loaded from the vault (its trajectory recomputed); then the second, which
  // evicts the first from the work slot: the first's ACK is then checked against the CRC the
  // vault kept, so a reload that changed one byte of the stream fails here.
  std::unique_ptr<testing::Decoded> first = transfer(*rig, frame_spec::kOldestCapture);
  EXPECT_EQ(first->header.capture_id, 1);
  EXPECT_EQ(first->raw.size(), expected[0].samples);
  std::unique_ptr<testing::Decoded> second = transfer(*rig, 2);
  EXPECT_EQ(second->header.capture_id, 2);
  EXPECT_EQ(rig->ack(1, first->end.crc32 ^ 1u), CommandResult::CrcMismatch);
  EXPECT_EQ(rig->vault()->held(), expected.size()) << "a wrong CRC forgets nothing";
  EXPECT_EQ(rig->ack(1, first->end.crc32), CommandResult::Ok);
  EXPECT_EQ(rig->ack(2, second->end.crc32), CommandResult::Ok);
  for (size_t i = 2; i < expected.size(); ++i) {
    rig->device.poll();
    EXPECT_EQ(statusOf(*rig).oldest_capture_id, i + 1) << "oldest first";
    std::unique_ptr<testing::Decoded> d = transfer(*rig, frame_spec::kOldestCapture);
    EXPECT_EQ(d->header.capture_id, i + 1);
    // The samples on the wire are the CSV's window in measured order; the header says whether
    // the pipeline ran it from its closing still (devsim's "reversed").
    EXPECT_EQ(d->header.isEndAnchored(), expected[i].reversed) << expected[i].line;
    const std::vector<frame_spec::RawSample> want = expectedWindow(expected[i]);
    ASSERT_EQ(d->raw.size(), want.size()) << expected[i].line;
    for (size_t k = 0; k < want.size(); ++k) {
      ASSERT_EQ(memcmp(&d->raw[k], &want[k], sizeof want[k]), 0) << "sample " << k << " of " << expected[i].line;
    }
    EXPECT_EQ(rig->ack(static_cast<uint16_t>(i + 1), d->end.crc32), CommandResult::Ok);
    EXPECT_EQ(rig->vault()->held(), expected.size() - i - 1);
  }
  rig->device.poll();
  EXPECT_EQ(statusOf(*rig).captures_held, 0);
  EXPECT_EQ(rig->startTransfer(frame_spec::kOldestCapture), CommandResult::NoSuchCapture);
}

// The trajectory frames of every held throw run forward: the fastest sample is at the release
// devsim prints (counted from the window's start), the velocity points the way the position
// moves, and the stream of the throw just kept equals the one rebuilt from the vault.
TEST_F(DeviceContinuousCrosscheck, EndAnchoredThrowsGoOutForwardWithTheirFlagAndAForwardTrajectory) {
  std::unique_ptr<DeviceRig> rig = continuousRig();
  rig->stream(session_->readings);
  const std::vector<DevsimThrow>& expected = session_->throws;
  ASSERT_EQ(rig->vault()->held(), expected.size());
  size_t anchored = 0;
  rig->connect(247);
  const uint16_t last = static_cast<uint16_t>(expected.size());
  std::unique_ptr<testing::Decoded> kept = transfer(*rig, last);  // still in the work slot
  const std::vector<std::vector<uint8_t>> kept_bytes = rig->ble.notifications;
  for (size_t i = 0; i < expected.size(); ++i) {
    const DevsimThrow& t = expected[i];
    std::unique_ptr<testing::Decoded> d = transfer(*rig, static_cast<uint16_t>(i + 1));  // from the vault
    if (i + 1 == last) {
      EXPECT_EQ(rig->ble.notifications, kept_bytes) << "the reload sends the stream it had when kept";
    }
    EXPECT_EQ(d->header.isEndAnchored(), t.reversed) << t.line;
    anchored += d->header.isEndAnchored() ? 1 : 0;
    const uint32_t stride = d->header.traj_stride;
    ASSERT_GT(stride, 0u);
    ASSERT_FALSE(d->traj.empty());
    size_t peak = 0;
    for (size_t k = 1; k < d->traj.size(); ++k) {
      if (d->traj[k].speed_mmps > d->traj[peak].speed_mmps) peak = k;
    }
    std::vector<double> time_s(d->raw.size(), 0.0);
    for (size_t k = 1; k < d->raw.size(); ++k) time_s[k] = time_s[k - 1] + d->raw[k].dt_us * 1e-6;
    const double peak_s = time_s[std::min<size_t>(peak * stride, time_s.size() - 1)];
    EXPECT_NEAR(peak_s, t.release_s - t.start_s, (stride + 1) / 476.0) << "trajectory peak in forward time: " << t.line;
    EXPECT_NEAR(d->traj[peak].speed_mmps, t.peak_mps * 1000.0, 0.01 * t.peak_mps * 1000.0) << t.line;
    // Forward velocity: around the peak, the position moves the way the velocity points.
    double along = 0.0;
    for (size_t k = peak > 3 ? peak - 3 : 0; k + 1 < d->traj.size() && k < peak + 3; ++k) {
      for (int a = 0; a < 3; ++a) {
        along += static_cast<double>(d->traj[k + 1].position_mm[a] - d->traj[k].position_mm[a]) * d->traj[k].velocity_mmps[a];
      }
    }
    EXPECT_GT(along, 0.0) << "velocity and position disagree on the direction of time: " << t.line;
  }
  EXPECT_EQ(kept->header.isEndAnchored(), expected.back().reversed);
  EXPECT_GT(anchored, 0u) << "the session must have an end-anchored window for this test to mean something";
}

TEST_F(DeviceContinuousCrosscheck, AFullVaultKeepsWhatItHoldsRefusesTheNextThrowAndSaysSo) {
  std::unique_ptr<DeviceRig> rig = continuousRig(2);
  // The flash as the two kept throws left it, snapshotted when the second was kept.
  std::vector<std::vector<uint8_t>> kept_flash;
  rig->stream(session_->readings, [&] {
    if (kept_flash.empty() && rig->device.throwsKept() == 2) kept_flash = rig->session_flash->mem;
    return false;
  });
  const std::vector<DevsimThrow>& expected = session_->throws;
  EXPECT_EQ(rig->device.throwsKept(), 2u);
  EXPECT_EQ(rig->device.throwsRefused(), expected.size() - 2) << "every later throw refused";
  ASSERT_EQ(rig->ble.throws.size(), 2u) << "no summary for a throw that was not kept";
  EXPECT_EQ(rig->session_flash->mem, kept_flash) << "nothing held was overwritten";
  rig->device.poll();
  frame_spec::DeviceStatus st = statusOf(*rig);
  EXPECT_NE(st.vault_flags & frame_spec::spec::kVaultFlagFull, 0);
  EXPECT_EQ(st.captures_held, 2);
  EXPECT_EQ(st.vault_capacity, 2);
  ASSERT_FALSE(rig->display.shown.empty());
  EXPECT_EQ(rig->display.shown.back().screen, core::Screen::VaultFull);
  EXPECT_EQ(summaryOf(rig->ble.throws[0]).throw_id, 1);
  EXPECT_NEAR(summaryOf(rig->ble.throws[1]).peak_speed_cmps, expected[1].peak_mps * 100.0, 1.0);
  // delete_throw makes room: no longer full, and the OLED leaves the "full" screen.
  EXPECT_EQ(rig->deleteThrow(1), CommandResult::Ok);
  EXPECT_EQ(rig->deleteThrow(1), CommandResult::NoSuchCapture);
  rig->advance(50);
  st = statusOf(*rig);
  EXPECT_EQ(st.vault_flags & frame_spec::spec::kVaultFlagFull, 0);
  EXPECT_NE(rig->display.shown.back().screen, core::Screen::VaultFull);
}

TEST_F(DeviceContinuousCrosscheck, TheNumberGoesOutInAStatusBeforeThePutAndThePutErasesNothing) {
  // Latency (bench/device-latency.md): between the cut and the summary the put only programs (its
  // region was erased ahead, >= 100 ms after the previous summary, before the next cut), and the
  // number is on the phone first in a status that promises nothing held.
  std::unique_ptr<DeviceRig> rig = continuousRig();
  rig->ble.keep_statuses = true;
  rig->ble.statuses.clear();
  rig->ble.throws_at_status.clear();
  struct Kept {
    int erases_at_cut, erases_at_summary;
    uint32_t summary_ms;
  };
  std::vector<Kept> kept;
  std::vector<int> erases_at_cut_of;  // per window cut
  std::vector<uint32_t> erase_ms;     // when an erase ahead ran
  int erases_before = rig->session_flash->erases;
  core::DeviceState before = rig->device.state();
  size_t summaries = rig->ble.throws.size();
  rig->stream(session_->readings, [&] {
    const core::DeviceState now = rig->device.state();
    if (before != core::DeviceState::Processing && now == core::DeviceState::Processing) {
      erases_at_cut_of.push_back(rig->session_flash->erases);
    }
    if (rig->ble.throws.size() > summaries) {
      kept.push_back(Kept{erases_at_cut_of.empty() ? -1 : erases_at_cut_of.back(), rig->session_flash->erases,
                          rig->clock.now_ms});
    } else if (rig->session_flash->erases > erases_before) {
      erase_ms.push_back(rig->clock.now_ms);
    }
    erases_before = rig->session_flash->erases;
    summaries = rig->ble.throws.size();
    before = now;
    return false;
  });
  const std::vector<DevsimThrow>& expected = session_->throws;
  ASSERT_EQ(kept.size(), expected.size());
  for (size_t i = 0; i < kept.size(); ++i) {
    EXPECT_EQ(kept[i].erases_at_summary, kept[i].erases_at_cut) << "throw " << i + 1 << ": the put erased a region";
  }
  // An erase ahead after each summary (the mount's ran at the first poll): 100 ms after it, so
  // the summary is on air first, and still in the walk back.
  for (size_t i = 0; i + 1 < kept.size(); ++i) {
    const bool erased = std::any_of(erase_ms.begin(), erase_ms.end(), [&](uint32_t ms) {
      return ms >= kept[i].summary_ms + 100 && ms <= kept[i].summary_ms + 110;
    });
    EXPECT_TRUE(erased) << "throw " << i + 1 << ": no erase ahead 100-110 ms after its summary at " << kept[i].summary_ms
                        << " ms";
    EXPECT_FALSE(std::any_of(erase_ms.begin(), erase_ms.end(), [&](uint32_t ms) {
      return ms > kept[i].summary_ms && ms < kept[i].summary_ms + 100;
    })) << "throw " << i + 1 << ": an erase before its summary had 100 ms to go out";
  }
  EXPECT_EQ(rig->device.vaultFailures(), 0u);
  // The status with each throw's number: state processing, the throws held before it, sent
  // before its summary.
  for (size_t i = 0; i < rig->ble.throws.size(); ++i) {
    const frame_spec::ThrowSummary t = summaryOf(rig->ble.throws[i]);
    bool found = false;
    for (size_t k = 0; k < rig->ble.statuses.size() && !found; ++k) {
      frame_spec::DeviceStatus st = {};
      ASSERT_TRUE(frame_spec::statusDecode(rig->ble.statuses[k].data(), rig->ble.statuses[k].size(), &st).ok());
      if (st.last_peak_speed_cmps != t.peak_speed_cmps) continue;
      found = true;
      EXPECT_EQ(st.state, static_cast<uint8_t>(core::DeviceState::Processing)) << "throw " << i + 1;
      EXPECT_EQ(rig->ble.throws_at_status[k], i) << "throw " << i + 1 << ": the number before its summary";
      EXPECT_EQ(st.captures_held, i) << "throw " << i + 1 << ": the status does not count it held yet";
    }
    EXPECT_TRUE(found) << "no status carried throw " << i + 1 << "'s number " << t.peak_speed_cmps << " cm/s";
  }
}

TEST_F(DeviceContinuousCrosscheck, APowerLossInTheMiddleOfAPutKeepsEveryThrowAlreadyHeld) {
  // Uncut: where the second throw's put starts in the flash's steps, and how many it takes.
  long second_put_from = -1, second_put_to = -1;
  std::vector<std::vector<uint8_t>> summaries;
  {
    std::unique_ptr<DeviceRig> rig = continuousRig();
    rig->stream(session_->readings, [&] {
      if (second_put_from < 0 && rig->device.throwsKept() == 1) second_put_from = rig->session_flash->steps;
      if (second_put_to < 0 && rig->device.throwsKept() == 2) second_put_to = rig->session_flash->steps;
      return second_put_to >= 0;
    });
    summaries = rig->ble.throws;
  }
  ASSERT_GT(second_put_from, 0);
  ASSERT_GT(second_put_to, second_put_from + 2) << "erase, body blocks, head";
  const long steps = second_put_to - second_put_from;
  // The cut before the erase, in the body, before the head, and after the whole put.
  for (const long cut : {0L, steps / 2, steps - 1, steps}) {
    SCOPED_TRACE("power cut before step " + std::to_string(cut) + " of " + std::to_string(steps));
    fakes::NorFlash flash(core::kSessionVaultRegions, core::kSessionVaultRegionBytes);
    flash.cut_at = second_put_from + cut;
    {
      std::unique_ptr<DeviceRig> rig = continuousRig(core::kSessionVaultRegions, &flash);
      rig->stream(session_->readings, [&] { return rig->device.throwsKept() + rig->device.throwsLost() >= 2; });
      EXPECT_EQ(rig->device.throwsLost(), cut < steps ? 1u : 0u);
      rig->device.poll();
      EXPECT_EQ((statusOf(*rig).vault_flags & frame_spec::spec::kVaultFlagStorageError) != 0, cut < steps)
          << "status says a throw was lost to the flash";
    }
    // Reboot: a new device mounts what the flash holds.
    flash.powerOn();
    std::unique_ptr<DeviceRig> rebooted = continuousRig(core::kSessionVaultRegions, &flash);
    const uint32_t expect_held = cut < steps ? 1u : 2u;
    EXPECT_EQ(rebooted->vault()->held(), expect_held);
    rebooted->ble.throws.clear();
    EXPECT_EQ(rebooted->listHeld(), CommandResult::Ok);
    ASSERT_EQ(rebooted->ble.throws.size(), expect_held);
    for (uint32_t i = 0; i < expect_held; ++i) EXPECT_EQ(rebooted->ble.throws[i], summaries[i]) << "throw " << i + 1;
    rebooted->connect(247);
    std::unique_ptr<testing::Decoded> d = transfer(*rebooted, frame_spec::kOldestCapture);
    EXPECT_EQ(d->header.capture_id, 1);
    EXPECT_EQ(d->raw.size(), session_->throws[0].samples);
    EXPECT_EQ(rebooted->ack(1, d->end.crc32), CommandResult::Ok);
  }
}

}  // namespace
}  // namespace moladis

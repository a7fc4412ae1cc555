// The on-device pipeline against the server's, live: `moladis simulate` makes a throw,
// `moladis process` (the Python pipeline) and the core (through the fake IMU, as on the
// device) both process it, and the peak speeds and both ends of their intervals must agree
// within 1 % of the peak, with the same flags (clip_fit_poor included). Running the Python
// side live (not a stored reference) catches drift whenever either side changes. Also checks
// that devsim's capture logs decode with the Python codec. A missing venv fails the test.
#include <gtest/gtest.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include "capture_csv.h"
#include "device_rig.h"
#include "moladis/core/pipeline.h"
#include "shell_support.h"

namespace moladis {
namespace {

const std::string kRepo = MOLADIS_REPO_ROOT;
const std::string kMoladis = kRepo + "/.venv/bin/moladis";
const std::string kPython = kRepo + "/.venv/bin/python";
const std::string kDevsim = MOLADIS_DEVSIM;

// stderr joins stdout, so a failed command's message lands in the assertion's output.
int run(const std::string& command, std::string* out) { return testing::run(command + " 2>&1", out); }

std::string jsonFlags(const std::string& json) {
  const std::regex re("\"flags\": ?\\[([^\\]]*)\\]");
  std::smatch m;
  if (!std::regex_search(json, m, re)) return "<none>";
  return std::regex_replace(std::string(m[1]), std::regex(" "), "");
}

class Crosscheck : public ::testing::Test {
 protected:
  void SetUp() override {
    struct stat st;
    ASSERT_EQ(stat(kMoladis.c_str(), &st), 0)
        << "the Python pipeline is needed for this check: expected " << kMoladis
        << " (make setup creates it), found nothing";
    char tmpl[] = "/tmp/moladis-crosscheck-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir = tmpl;
  }
  void TearDown() override {
    if (!dir.empty()) {
      std::string ignored;
      run("rm -rf '" + dir + "'", &ignored);
    }
  }

  // Simulates a throw; returns the CSV path.
  std::string simulate(int seed, const std::string& sensor, const std::string& generator = "simulator") {
    const std::string csv = dir + "/c" + std::to_string(seed) + sensor + generator + ".csv";
    std::string out;
    const int rc = run(kMoladis + " simulate --seed " + std::to_string(seed) + " --sensor " + sensor +
                           " --generator " + generator + " --out '" + csv + "' --truth '" + dir + "/truth.csv'",
                       &out);
    EXPECT_EQ(rc, 0) << out;
    return csv;
  }

  std::string dir;
};

struct Case {
  int seed;
  const char* sensor;
  const char* generator;
  // > 0: from this sample on, the gyroscope's z reads 300 dps, so the motion never ends in a
  // still: no velocity constraint, the clipped stretch takes the unconstrained fit.
  int spin_from_sample;
};

// Rewrites the capture CSV's gz_dps column (the 7th) from data row `from` on.
void spinFrom(const std::string& csv, int from) {
  std::ifstream in(csv);
  std::string line, out;
  int row = -1;  // the header
  while (std::getline(in, line)) {
    if (row >= from) {
      size_t pos = 0;
      for (int comma = 0; comma < 6; ++comma) pos = line.find(',', pos) + 1;
      const size_t next = line.find(',', pos);
      line = line.substr(0, pos) + "300.0" + (next == std::string::npos ? "" : line.substr(next));
    }
    out += line + "\n";
    ++row;
  }
  in.close();
  std::ofstream(csv) << out;
}

class PipelineCrosscheck : public Crosscheck, public ::testing::WithParamInterface<Case> {};

TEST_P(PipelineCrosscheck, PeakSpeedWithinOnePercentOfThePythonPipeline) {
  const Case c = GetParam();
  const core::SensorConfig* sensor = core::sensorConfigByName(c.sensor);
  ASSERT_NE(sensor, nullptr);
  const std::string csv = simulate(c.seed, c.sensor, c.generator);
  if (c.spin_from_sample > 0) spinFrom(csv, c.spin_from_sample);
  std::string py;
  ASSERT_EQ(run(kMoladis + " process '" + csv + "' --out '" + dir + "/traj.csv' --accel-range-g " +
                    std::to_string(sensor->accel_range_g) + " --gyro-range-dps " +
                    std::to_string(sensor->gyro_range_dps),
                &py),
            0)
      << py;
  const double py_peak = testing::number(py, "peak_speed_mps");
  ASSERT_TRUE(std::isfinite(py_peak)) << py;

  tools::CsvCapture capture;
  std::string error;
  ASSERT_TRUE(tools::readCaptureCsv(csv, &capture, &error)) << error;
  std::vector<core::ImuReading> readings;
  EXPECT_EQ(tools::captureToReadings(capture, *sensor, &readings), 0u);
  fakes::DeviceRig rig(*sensor);
  rig.capture(readings);
  ASSERT_EQ(rig.device.state(), core::DeviceState::Ready);
  const core::CaptureSummary& s = rig.store->newestHeld()->summary;
  const double dev_peak = s.peak_speed_mps;
  EXPECT_NEAR(dev_peak, py_peak, 0.01 * py_peak)
      << "device " << dev_peak << " m/s, server " << py_peak << " m/s";
  // The interval (moladis-1.6's, widened to include moladis-1.7's smooth estimate) follows:
  // both ends within 1 % of the speed, same verdict on whether clipped samples were
  // reconstructed.
  EXPECT_NEAR(s.peak_speed_low_mps, testing::number(py, "peak_speed_low_mps"), 0.01 * py_peak);
  EXPECT_NEAR(s.peak_speed_high_mps, testing::number(py, "peak_speed_high_mps"), 0.01 * py_peak);
  EXPECT_LE(s.peak_speed_low_mps, dev_peak);
  EXPECT_GE(s.peak_speed_high_mps, dev_peak);
  EXPECT_EQ(s.peak_speed_reconstructed, py.find("\"peak_speed_reconstructed\": true") != std::string::npos);
  // The OLED shows what the status carries: the same peak, in cm/s.
  EXPECT_NEAR(rig.device.lastPeakSpeedCmps(), py_peak * 100.0, py_peak);

  const char* names[8];
  const uint32_t n = core::pipelineFlagNames(s.flags, names, 8);
  std::string flags;
  for (uint32_t i = 0; i < n; ++i) flags += (i ? ",\"" : "\"") + std::string(names[i]) + "\"";
  EXPECT_EQ(flags, jsonFlags(py));
  EXPECT_NEAR(s.clipped_ms, testing::number(py, "clipped_ms"), 2.5);  // one sample
  EXPECT_NEAR(s.release_height_m, testing::number(py, "release_height_m"), 0.02);

  // The trajectory the session carries (every kTrajStride-th sample; rewritten after
  // moladis-1.7's refit) against the server's at the same samples.
  const core::CaptureSlot& slot = *rig.store->newestHeld();
  std::ifstream traj(dir + "/traj.csv");
  std::string line;
  std::getline(traj, line);  // header: time_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,speed_mps
  double worst_speed = 0.0, worst_position = 0.0;
  uint32_t compared = 0;
  for (uint32_t row = 0; std::getline(traj, line); ++row) {
    if (row % slot.header.traj_stride != 0 || row / slot.header.traj_stride >= slot.traj_count) continue;
    double v[8];
    ASSERT_EQ(sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2], &v[3], &v[4], &v[5],
                     &v[6], &v[7]),
              8)
        << line;
    const frame_spec::TrajectorySample& t = slot.traj[row / slot.header.traj_stride];
    worst_speed = std::max(worst_speed, std::fabs(t.speed_mmps * 1e-3 - v[7]));
    for (int a = 0; a < 3; ++a) worst_position = std::max(worst_position, std::fabs(t.position_mm[a] * 1e-3 - v[1 + a]));
    ++compared;
  }
  EXPECT_EQ(compared, slot.traj_count);
  // Measured: <= 1.4 mm/s and 1.2 mm on these throws (the mm, mm/s int16 rounding is 0.5).
  EXPECT_LE(worst_speed, 0.01 * py_peak) << "largest trajectory speed difference, m/s";
  EXPECT_LE(worst_position, 0.01) << "largest trajectory position difference, m";
}

// Seeds 1 and 8 do not clip; the others clip at 16 g for 10-400 ms; lsm9ds1_8g clips longest.
// moladis-1.6 fits every stretch a still closes under its velocity constraint: one stretch on
// the simulator's throws and the held-out generators' (perturbed_turn seed 4, segment_chain
// seed 7); two (perturbed_turn seed 14) and three (segment_chain seed 20) sharing one closing
// still, fitted twice over; and, spinning from sample 1800 on (no closing still), seed 2's
// stretch (samples 1461-1607) by the unconstrained fit with its held-out residual. moladis-1.7
// then refits every run a still closes with the smoothest excess (clip_smooth): it moves the
// peak 0.4 % on seed 2 (25.50 -> 25.40 m/s), 20 % on perturbed_turn seed 14 (15.71 -> 18.81,
// the interval's high end widened to it) and, on keyframe_ik seed 2 (the fourth generator),
// 7 % (29.33 -> 31.47, past 1.6's high end 30.31); spinning, seed 2 keeps 1.6's fit.
INSTANTIATE_TEST_SUITE_P(Throws, PipelineCrosscheck,
                         ::testing::Values(Case{1, "lsm9ds1_16g", "simulator", 0},
                                           Case{2, "lsm9ds1_16g", "simulator", 0},
                                           Case{8, "lsm9ds1_16g", "simulator", 0},
                                           Case{3, "bmi270", "simulator", 0},
                                           Case{5, "lsm9ds1_8g", "simulator", 0},
                                           Case{4, "bmi270", "perturbed_turn", 0},
                                           Case{7, "lsm9ds1_16g", "segment_chain", 0},
                                           Case{14, "lsm9ds1_8g", "perturbed_turn", 0},
                                           Case{20, "lsm9ds1_8g", "segment_chain", 0},
                                           Case{2, "lsm9ds1_16g", "keyframe_ik", 0},
                                           Case{2, "lsm9ds1_16g", "simulator", 1800}),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return std::string(info.param.generator) + "_" + info.param.sensor +
                                  "_seed" + std::to_string(info.param.seed) +
                                  (info.param.spin_from_sample > 0
                                       ? "_spinning_from" + std::to_string(info.param.spin_from_sample)
                                       : "");
                         });

// devsim's logs as the Python codec (the server's) reads them.
class DevsimLogs : public Crosscheck {
 protected:
  std::string decodeWithPython(const std::string& log) {
    std::string out;
    run(kPython + " -c \"import sys; from moladis.frames import decode_capture_log; "
                  "s = decode_capture_log(open(sys.argv[1], 'rb').read()); "
                  "print('ok', s.header.capture_id, len(s.raw), len(s.trajectory), s.end.crc32)\" '" +
            log + "'",
        &out);
    return out;
  }
};

TEST_F(DevsimLogs, CompleteLogDecodesAndMatchesTheSummary) {
  const std::string csv = simulate(2, "lsm9ds1_16g");
  std::string out;
  ASSERT_EQ(run(kDevsim + " '" + csv + "' --mtu 247 --out '" + dir + "/a.log' --capture-id 7 " +
                    "--notifications-out '" + dir + "/a.json'",
                &out),
            0)
      << out;
  EXPECT_EQ(testing::number(out, "notifications"), 265);
  EXPECT_EQ(testing::number(out, "capture_id"), 7);
  const long crc = static_cast<long>(testing::number(out, "crc32"));
  const std::string py = decodeWithPython(dir + "/a.log");
  EXPECT_EQ(py, "ok 7 2856 476 " + std::to_string(crc) + "\n");
}

TEST_F(DevsimLogs, DroppedNotificationsAreAGapUntilResent) {
  const std::string csv = simulate(1, "lsm9ds1_16g");
  std::string out;
  ASSERT_EQ(run(kDevsim + " '" + csv + "' --mtu 23 --out '" + dir + "/gap.log' --drop 5,17", &out), 0)
      << out;
  EXPECT_NE(decodeWithPython(dir + "/gap.log").find("sequence_gap"), std::string::npos);
  ASSERT_EQ(run(kDevsim + " '" + csv + "' --mtu 23 --out '" + dir + "/re.log' --drop 5,17,18 " +
                    "--resend-dropped",
                &out),
            0)
      << out;
  EXPECT_EQ(testing::number(out, "resent"), 3);
  EXPECT_EQ(decodeWithPython(dir + "/re.log").rfind("ok 1 2856 476", 0), 0u);
}

TEST_F(DevsimLogs, DuplicatedNotificationIsRejectedAsTheSpecSays) {
  const std::string csv = simulate(1, "lsm9ds1_16g");
  std::string out;
  ASSERT_EQ(run(kDevsim + " '" + csv + "' --mtu 185 --out '" + dir + "/dup.log' --dup 3", &out), 0)
      << out;
  EXPECT_NE(decodeWithPython(dir + "/dup.log").find("duplicate_sequence"), std::string::npos);
}

// Issue 22: devsim reads the add-on's own columns (hx_g,hy_g,hz_g) of `moladis simulate
// --sensor lsm9ds1_16g+adxl375`, and the server fuses the window the device keeps (the rows
// outside it are not recorded): the add-on measured the clip, within 1 % of the same throw
// fused from the CSV with the add-on at every sample.
TEST_F(DevsimLogs, TheAddOnWindowIsFusedByTheServer) {
  const std::string csv = simulate(2, "lsm9ds1_16g+adxl375");
  std::string out;
  ASSERT_EQ(run(kDevsim + " '" + csv + "' --mtu 247 --highg adxl375 --out '" + dir + "/h.log'", &out), 0) << out;
  EXPECT_GT(testing::number(out, "highg_samples"), 100) << out;
  std::string py;
  run(kPython + " -c \"import sys, json; from moladis.frames import decode_capture_log, session_to_imu; "
                "from moladis.kinematics import process_imu; "
                "s = decode_capture_log(open(sys.argv[1], 'rb').read()); "
                "r = process_imu(session_to_imu(s), accel_range_g=s.header.accel_range_g, "
                "highg_range_g=s.header.highg.range_g); "
                "print(json.dumps(dict(accel_source=r.accel_source, flags=r.flags, peak_speed_mps=r.peak_speed_mps)))\" '" +
          dir + "/h.log'",
      &py);
  std::string full;
  ASSERT_EQ(run(kMoladis + " process '" + csv + "' --out '" + dir + "/traj.csv'", &full), 0) << full;
  ASSERT_NE(full.find("\"accel_source\": \"highg\""), std::string::npos) << full;
  EXPECT_NE(py.find("\"accel_source\": \"highg\""), std::string::npos) << py;
  EXPECT_EQ(py.find("highg_misaligned"), std::string::npos) << py;
  const double full_peak = testing::number(full, "peak_speed_mps");
  EXPECT_NEAR(testing::number(py, "peak_speed_mps"), full_peak, 0.01 * full_peak) << py;
}

// Issue 22 item 4: the device fuses the add-on itself (pipeline_highg.cpp, the port of
// kinematics/highg.py), so the OLED's number is the fused one. devsim replays the add-on's own
// CSV columns at the part's rate into the 200 Hz window; the server processes the log devsim
// sends, and the peak and both interval ends agree within 1 % of the peak, with the same flags.
struct AddOnCase {
  int seed;
  const char* sensor;
  const char* generator;
  const char* part;
  // The breakout mounted turned by this many degrees about `axis` (0 = parallel): the header
  // still says identity, so only the alignment's rotation can find it.
  double turned_deg = 0.0;
  int axis = 2;
};

// Rewrites the CSV's hx_g,hy_g,hz_g (its last three columns) as an add-on mounted turned:
// v_addon = R^T v_imu, R the rotation by `deg` about `axis` (v_imu = R v_addon).
void turnAddOn(const std::string& csv, double deg, int axis) {
  const double c = std::cos(deg * M_PI / 180.0), s = std::sin(deg * M_PI / 180.0);
  const int i = (axis + 1) % 3, j = (axis + 2) % 3;
  double r[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  r[i][i] = c;
  r[i][j] = -s;
  r[j][i] = s;
  r[j][j] = c;
  std::ifstream in(csv);
  std::string line, out;
  std::getline(in, line);
  out = line + "\n";
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    size_t start = 0;
    for (size_t comma; (comma = line.find(',', start)) != std::string::npos; start = comma + 1) {
      cells.push_back(line.substr(start, comma - start));
    }
    cells.push_back(line.substr(start));
    const size_t h = cells.size() - 3;
    double v[3], turned[3];
    for (int k = 0; k < 3; ++k) v[k] = std::stod(cells[h + k]);
    for (int k = 0; k < 3; ++k) turned[k] = r[0][k] * v[0] + r[1][k] * v[1] + r[2][k] * v[2];  // R^T v
    char buf[64];
    for (int k = 0; k < 3; ++k) {
      snprintf(buf, sizeof buf, "%.6f", turned[k]);
      cells[h + k] = buf;
    }
    for (size_t k = 0; k < cells.size(); ++k) out += (k ? "," : "") + cells[k];
    out += "\n";
  }
  in.close();
  std::ofstream(csv) << out;
}

class AddOnCrosscheck : public DevsimLogs, public ::testing::WithParamInterface<AddOnCase> {};

TEST_P(AddOnCrosscheck, TheFusedPeakAndIntervalWithinOnePercentOfTheServer) {
  const AddOnCase c = GetParam();
  const std::string csv = simulate(c.seed, c.sensor, c.generator);
  std::string parallel;
  if (c.turned_deg != 0.0) {
    // The same throw with the breakout parallel, as the server fuses it from the CSV.
    ASSERT_EQ(run(kMoladis + " process '" + csv + "' --out '" + dir + "/p.csv'", &parallel), 0) << parallel;
    turnAddOn(csv, c.turned_deg, c.axis);
  }
  std::string dev;
  ASSERT_EQ(run(kDevsim + " '" + csv + "' --mtu 247 --sensor " + std::string(c.sensor).substr(0, std::string(c.sensor).find('+')) +
                    " --highg " + c.part + " --out '" + dir + "/h.log'",
                &dev),
            0)
      << dev;
  std::string py;
  ASSERT_EQ(run(kPython + " -c \"import sys, json; from moladis.frames import decode_capture_log, session_to_imu; "
                          "from moladis.kinematics import process_imu; "
                          "s = decode_capture_log(open(sys.argv[1], 'rb').read()); "
                          "r = process_imu(session_to_imu(s), accel_range_g=s.header.accel_range_g, "
                          "gyro_range_dps=s.header.gyro_range_dps, highg_range_g=s.header.highg.range_g); "
                          "print(json.dumps(dict(accel_source=r.accel_source, flags=r.flags, highg_fused=r.highg_fused, "
                          "peak_speed_mps=r.peak_speed_mps, peak_speed_low_mps=r.peak_speed_low_mps, "
                          "peak_speed_high_mps=r.peak_speed_high_mps)))\" '" +
                    dir + "/h.log'",
                &py),
            0)
      << py;
  ASSERT_NE(py.find("\"accel_source\": \"highg\""), std::string::npos) << py;  // the IMU clipped, the add-on measured
  const double py_peak = testing::number(py, "peak_speed_mps");
  ASSERT_TRUE(std::isfinite(py_peak)) << py;
  EXPECT_NEAR(testing::number(dev, "peak_speed_mps"), py_peak, 0.01 * py_peak) << dev << py;
  EXPECT_NEAR(testing::number(dev, "peak_speed_low_mps"), testing::number(py, "peak_speed_low_mps"), 0.01 * py_peak) << dev << py;
  EXPECT_NEAR(testing::number(dev, "peak_speed_high_mps"), testing::number(py, "peak_speed_high_mps"), 0.01 * py_peak) << dev << py;
  EXPECT_EQ(jsonFlags(dev), jsonFlags(py));  // no accel_clipped: nothing was left to reconstruct
  // The OLED shows what the status carries (SPEC 7 offset 12, u16 cm/s): the fused peak.
  const std::regex status_re("\"status_hex\":\"([0-9a-f]+)\"");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(dev, m, status_re)) << dev;
  const std::string status = m[1];
  ASSERT_GE(status.size(), 28u) << status;
  const int cmps = std::stoi(status.substr(24, 2), nullptr, 16) + 256 * std::stoi(status.substr(26, 2), nullptr, 16);
  EXPECT_NEAR(cmps, py_peak * 100.0, 1.0) << status;
  if (c.turned_deg != 0.0) {
    // Found from the data: the fused peak as with the breakout parallel (measured: within 0.3 %).
    const double parallel_peak = testing::number(parallel, "peak_speed_mps");
    EXPECT_NEAR(testing::number(dev, "peak_speed_mps"), parallel_peak, 0.01 * parallel_peak) << dev << parallel;
  }
}

// Clipped throws of both IMUs, of our simulator and two blind generators, and the H3LIS331DL (5
// readings per 5 ms) as well as the ADXL375 (4).
INSTANTIATE_TEST_SUITE_P(Throws, AddOnCrosscheck,
                         ::testing::Values(AddOnCase{2, "lsm9ds1_16g+adxl375", "simulator", "adxl375"},
                                           AddOnCase{3, "lsm9ds1_16g+adxl375", "simulator", "h3lis331dl"},
                                           AddOnCase{5, "bmi270+adxl375", "simulator", "adxl375"},
                                           AddOnCase{4, "lsm9ds1_16g+adxl375", "perturbed_turn", "adxl375"},
                                           AddOnCase{2, "lsm9ds1_16g+adxl375", "keyframe_ik", "adxl375"},
                                           AddOnCase{2, "lsm9ds1_16g+adxl375", "simulator", "adxl375", 90.0, 2},
                                           AddOnCase{3, "lsm9ds1_16g+adxl375", "simulator", "adxl375", 180.0, 0},
                                           AddOnCase{4, "bmi270+adxl375", "simulator", "adxl375", 120.0, 1}),
                         [](const ::testing::TestParamInfo<AddOnCase>& info) {
                           std::string sensor = info.param.sensor;
                           sensor = sensor.substr(0, sensor.find('+'));
                           return std::string(info.param.generator) + "_" + sensor + "_" + info.param.part + "_seed" +
                                  std::to_string(info.param.seed) +
                                  (info.param.turned_deg != 0.0
                                       ? "_turned" + std::to_string(static_cast<int>(info.param.turned_deg)) + "_about" +
                                             std::string(1, "xyz"[info.param.axis])
                                       : "");
                         });

TEST_F(DevsimLogs, BadInputIsNamed) {
  const std::string csv = dir + "/bad.csv";
  FILE* f = fopen(csv.c_str(), "w");
  ASSERT_NE(f, nullptr);
  fputs("time_s,ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps\n0.0,0,0,1,0,0,0\n0.002,0,x,1,0,0,0\n", f);
  fclose(f);
  std::string out;
  EXPECT_EQ(run(kDevsim + " '" + csv + "' --mtu 247 --out '" + dir + "/x.log'", &out), 2);
  EXPECT_NE(out.find("line 3, column 3: expected a number, got 'x'"), std::string::npos) << out;
  EXPECT_EQ(run(kDevsim + " '" + csv + "' --mtu 247 --out '" + dir + "/x.log' --sensor lsm303", &out), 2);
  EXPECT_NE(out.find("--sensor: expected one of lsm9ds1_16g, lsm9ds1_8g, bmi270, got 'lsm303'"),
            std::string::npos)
      << out;
}

}  // namespace
}  // namespace moladis

// The device's continuous mode against `moladis detect`, live: sessions from both generators
// (ours, bench/moladis_bench/sessions/own, and the blind one, .../blind) go through the
// Python reference and through `moladis-devsim --continuous` (the core's detector and
// pipeline); both must find the same throws, the release within one sample and the peak
// within 1 %. A missing venv or bench package fails the test.
#include <gtest/gtest.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "shell_support.h"

namespace moladis {
namespace {

const std::string kRepo = MOLADIS_REPO_ROOT;
const std::string kPython = kRepo + "/.venv/bin/python";
const std::string kDevsim = MOLADIS_DEVSIM;

using testing::number;
using testing::run;

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.find("\"start_s\"") != std::string::npos) out.push_back(line);
  }
  return out;
}

struct Session {
  const char* generator;  // "own" or "blind"
  int seed;
  const char* hand;
  double minutes;
  int throws;
};

class DetectCrosscheck : public ::testing::TestWithParam<Session> {
 protected:
  void SetUp() override {
    struct stat st;
    ASSERT_EQ(stat(kPython.c_str(), &st), 0)
        << "the Python reference is needed: expected " << kPython << " (make setup), found nothing";
    char tmpl[] = "/tmp/moladis-detect-xcheck-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir = tmpl;
  }
  void TearDown() override {
    std::string ignored;
    if (!dir.empty()) run("rm -rf '" + dir + "'", &ignored);
  }
  std::string dir;
  // A 9 min blind2 session (bench/blind2/generate.py, `seed`) through both detectors: its truth
  // file and each side's lines.
  void detectBlind2(int seed, std::string* truth, std::vector<std::string>* py, std::vector<std::string>* dev) {
    const std::string name = dir + "/blind2-" + std::to_string(seed);
    std::string out;
    const std::string gen = std::string("cd '") + kRepo + "' && '" + kPython + "' bench/blind2/generate.py '" + dir +
                            "' --sessions 1 --minutes 9 --seed " + std::to_string(seed) + " 2>&1";
    ASSERT_EQ(run(gen, &out), 0) << gen << "\n" << out;
    ASSERT_EQ(run("cat '" + name + ".truth.json'", truth), 0);
    std::string a, b;
    ASSERT_EQ(run("'" + kPython + "' -m moladis.cli detect '" + name + ".csv' 2>&1", &a), 0) << a;
    ASSERT_EQ(run("'" + kDevsim + "' --continuous '" + name + ".csv' 2>&1", &b), 0) << b;
    *py = lines(a);
    *dev = lines(b);
  }
};

TEST_P(DetectCrosscheck, SameThrowsReleaseWithinOneSamplePeakWithinOnePercent) {
  const Session s = GetParam();
  std::string out;
  const std::string gen = std::string("cd '") + kRepo + "' && PYTHONPATH=bench '" + kPython +
                          "' -m moladis_bench.sessions." + s.generator + " --seed " + std::to_string(s.seed) +
                          " --minutes " + std::to_string(s.minutes) + " --throws " + std::to_string(s.throws) +
                          " --hand " + s.hand + " --out '" + dir + "' 2>&1";
  ASSERT_EQ(run(gen, &out), 0) << gen << "\n" << out;
  const std::string csv = dir + "/" + (std::string(s.generator) == "own" ? "own_seed" : "blind_seed") +
                          std::to_string(s.seed) + ".csv";
  std::string py, dev;
  ASSERT_EQ(run("'" + kPython + "' -m moladis.cli detect '" + csv + "' 2>&1", &py), 0) << py;
  ASSERT_EQ(run("'" + kDevsim + "' --continuous '" + csv + "' 2>&1", &dev), 0) << dev;
  const std::vector<std::string> a = lines(py), b = lines(dev);
  ASSERT_FALSE(a.empty()) << "the reference found no throw in " << s.throws << " thrown:\n" << py;
  ASSERT_EQ(a.size(), b.size()) << "python:\n" << py << "device:\n" << dev;
  const double period_s = 1.0 / 476.0;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(number(a[i], "start_s"), number(b[i], "start_s"), 1e-6) << a[i] << "\n" << b[i];
    EXPECT_NEAR(number(a[i], "end_s"), number(b[i], "end_s"), 1e-6) << a[i] << "\n" << b[i];
    EXPECT_LE(std::fabs(number(a[i], "release_s") - number(b[i], "release_s")), 1.01 * period_s)
        << a[i] << "\n" << b[i];
    const double peak = number(a[i], "peak_speed_mps");
    EXPECT_NEAR(number(b[i], "peak_speed_mps"), peak, 0.01 * peak) << a[i] << "\n" << b[i];
    EXPECT_NEAR(number(b[i], "peak_speed_low_mps"), number(a[i], "peak_speed_low_mps"), 0.01 * peak);
    EXPECT_NEAR(number(b[i], "peak_speed_high_mps"), number(a[i], "peak_speed_high_mps"), 0.01 * peak);
  }
}

// Issue 20 round 14: blind2 seed 6230's first throw has no still at either end (the still before
// it is more than 6 s back, the athlete walks off after it). Until round 13 both sides put its
// release 1.56 s early (the drifting speed peak of a window run back from a moving anchor); now
// both read it from the turn's whip (detectWhipPeak): the same sample on both, within 50 ms of
// the generator's truth, and an interval that holds the truth.
TEST_F(DetectCrosscheck, Blind2AThrowWithNoStillAtEitherEndIsFoundAtItsReleaseOnBothSides) {
  std::string truth;
  std::vector<std::string> a, b;
  ASSERT_NO_FATAL_FAILURE(detectBlind2(6230, &truth, &a, &b));
  std::smatch m;
  ASSERT_TRUE(std::regex_search(truth, m, std::regex("\"release_s\": ([0-9.]+),\\s*\"peak_speed_mps\": ([0-9.]+)")))
      << truth.substr(0, 400);
  const double true_release_s = std::stod(m[1]), true_peak = std::stod(m[2]);
  ASSERT_FALSE(a.empty());
  ASSERT_EQ(a.size(), b.size()) << "python:\n" << ::testing::PrintToString(a) << "device:\n" << ::testing::PrintToString(b);
  for (const std::vector<std::string>* side : {&a, &b}) {
    const std::string& first = side->front();
    EXPECT_NE(first.find("\"no_still_start\""), std::string::npos) << first;
    EXPECT_NE(first.find("\"no_still_end\""), std::string::npos) << first;
    EXPECT_NEAR(number(first, "release_s"), true_release_s, 0.05) << first;
    EXPECT_LE(number(first, "peak_speed_low_mps"), true_peak) << first;
    EXPECT_GE(number(first, "peak_speed_high_mps"), true_peak) << first;
  }
  EXPECT_LE(std::fabs(number(a[0], "release_s") - number(b[0], "release_s")), 1.01 / 476.0) << a[0] << "\n" << b[0];
}

// Issue 20 round 15: blind2 seed 6246 (fresh, left-handed) ends with a clipped 19.0 m/s turn
// whose end-anchored window has no still at its far end (no_still_end): its speed peak fell
// 0.506 s before the release, outside score.py's 0.5 s. The whip check now runs whenever a still
// is missing at an end: every throw of the session is found within 0.1 s of its release on both
// sides, at the same sample.
TEST_F(DetectCrosscheck, Blind2AnEndAnchoredWindowWithItsFarEndOpenIsFoundAtItsRelease) {
  std::string truth;
  std::vector<std::string> a, b;
  ASSERT_NO_FATAL_FAILURE(detectBlind2(6246, &truth, &a, &b));
  std::vector<double> releases;
  const std::regex release("\"release_s\": ([0-9.]+)");
  for (auto it = std::sregex_iterator(truth.begin(), truth.end(), release); it != std::sregex_iterator(); ++it)
    releases.push_back(std::stod((*it)[1]));
  ASSERT_EQ(releases.size(), 4u) << truth.substr(0, 600);
  ASSERT_EQ(a.size(), releases.size()) << ::testing::PrintToString(a);
  ASSERT_EQ(b.size(), releases.size()) << ::testing::PrintToString(b);
  for (size_t i = 0; i < releases.size(); ++i) {
    EXPECT_NEAR(number(a[i], "release_s"), releases[i], 0.1) << a[i];
    EXPECT_NEAR(number(b[i], "release_s"), releases[i], 0.1) << b[i];
    EXPECT_LE(std::fabs(number(a[i], "release_s") - number(b[i], "release_s")), 1.01 / 476.0) << a[i] << "\n" << b[i];
  }
  EXPECT_NE(a.back().find("\"no_still_end\""), std::string::npos) << a.back();
}

INSTANTIATE_TEST_SUITE_P(
    Sessions, DetectCrosscheck,
    ::testing::Values(Session{"own", 21, "right", 4.0, 4}, Session{"own", 22, "left", 4.0, 4},
                      Session{"blind", 21, "right", 3.0, 3}, Session{"blind", 22, "left", 3.0, 3}),
    [](const ::testing::TestParamInfo<Session>& info) {
      return std::string(info.param.generator) + "_seed" + std::to_string(info.param.seed) + "_" +
             info.param.hand;
    });

}  // namespace
}  // namespace moladis

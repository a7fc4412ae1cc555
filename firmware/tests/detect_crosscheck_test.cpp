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

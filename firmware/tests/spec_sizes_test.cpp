// SPEC 12's size table has a "v1 (firmware default)" row per MTU, measured by
// shared/frame_spec/tools/measure_sizes.py with the firmware's frame parameters. The device's
// own transfer of a 6 s capture must give exactly those numbers.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <string>

#include "test_support.h"

namespace moladis {
namespace {

struct Row {
  int mtu, stride, notifications, bytes_on_air, log_bytes;
};

std::vector<Row> firmwareRows() {
  std::ifstream spec(std::string(MOLADIS_REPO_ROOT) + "/shared/frame_spec/SPEC.md");
  EXPECT_TRUE(spec) << "expected shared/frame_spec/SPEC.md, found nothing";
  const std::regex re(
      R"(^\| v1 \(firmware default\) \| (\d+) \| (\d+) \| yes \| (\d+) \| (\d+) \| (\d+) \|)");
  std::vector<Row> rows;
  std::string line;
  std::smatch m;
  while (std::getline(spec, line)) {
    if (std::regex_search(line, m, re)) {
      rows.push_back(Row{std::stoi(m[1]), std::stoi(m[2]), std::stoi(m[3]), std::stoi(m[4]),
                         std::stoi(m[5])});
    }
  }
  return rows;
}

TEST(SpecSizes, SixSecondCaptureMatchesTheFirmwareRowsOfTheTable) {
  const std::vector<Row> rows = firmwareRows();
  ASSERT_EQ(rows.size(), 2u) << "expected the MTU 23 and 247 firmware rows in SPEC 12";
  fakes::DeviceRig rig(core::kLsm9ds1_16g);
  rig.capture(testing::syntheticThrow(core::kLsm9ds1_16g));
  ASSERT_EQ(rig.device.state(), core::DeviceState::Ready);
  for (const Row& row : rows) {
    EXPECT_EQ(row.stride, core::kTrajStride);
    rig.connect(static_cast<uint16_t>(row.mtu));
    rig.ble.notifications.clear();
    ASSERT_EQ(rig.startTransfer(0xFFFF), core::CommandResult::Ok);
    rig.drain();
    size_t on_air = 0;
    for (const auto& n : rig.ble.notifications) on_air += n.size();
    EXPECT_EQ(static_cast<int>(rig.ble.notifications.size()), row.notifications) << row.mtu;
    EXPECT_EQ(static_cast<int>(on_air), row.bytes_on_air) << row.mtu;
    EXPECT_EQ(static_cast<int>(testing::logOf(rig.ble.notifications).size()), row.log_bytes) << row.mtu;
  }
}

}  // namespace
}  // namespace moladis

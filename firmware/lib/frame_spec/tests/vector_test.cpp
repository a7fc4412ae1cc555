// One test per shared vector (shared/frame_spec/vectors/index.json): the decoder's answer
// equals expect_line byte for byte and, for round-trip vectors, encoding the expected value
// gives the vector's bytes back.
#include <gtest/gtest.h>

#include <map>

#include "test_support.h"

namespace moladis {
namespace frame_spec {
namespace test {
namespace {

using host::Bytes;
using host::Json;

std::string encodeExpected(const Vector& v, std::string* why) {
  const Json* value = nullptr;
  Bytes bytes;
  FrameError e = frameOk();
  if (v.kind == "log" || v.kind == "legacy") {
    value = v.expect.find("session");
    if (value == nullptr) return *why = "expect has no session", "";
    if (v.kind == "log") {
      host::Session s;
      e = host::sessionFromJson(*value, &s, why);
      if (e.ok()) e = host::encodeLog(s, s.chunk_bytes, &bytes);
    } else {
      host::LegacyLog l;
      e = host::legacyFromJson(*value, &l, why);
      if (e.ok()) e = host::encodeLegacyLog(l, &bytes);
    }
  } else if (v.kind == "status") {
    value = v.expect.find("status");
    if (value == nullptr) return *why = "expect has no status", "";
    DeviceStatus st;
    e = host::statusFromJson(*value, &st, why);
    bytes.resize(kStatusBytes);
    if (e.ok()) bytes.resize(statusEncode(st, bytes.data()));
  } else if (v.kind == "throw_summary") {
    value = v.expect.find("throw_summary");
    if (value == nullptr) return *why = "expect has no throw_summary", "";
    auto num = [&](const char* key) -> uint64_t {
      const Json* f = value->find(key);
      return f != nullptr && f->isInt() ? f->magnitude : 0;
    };
    const Json* detected = value->find("detected");
    const ThrowSummary t{static_cast<uint8_t>(num("summary_version")), detected != nullptr && detected->boolean,
                         static_cast<uint16_t>(num("throw_id")), num("release_unix_ms"),
                         static_cast<uint16_t>(num("peak_speed_cmps")), static_cast<uint16_t>(num("peak_speed_low_cmps")),
                         static_cast<uint16_t>(num("peak_speed_high_cmps")), static_cast<uint16_t>(num("sample_count"))};
    bytes.resize(kThrowSummaryBytes);
    bytes.resize(throwSummaryEncode(t, bytes.data()));
    if (host::throwSummaryJson(t) != host::jsonCanonical(*value)) *why = "the summary read back differs from expect";
  } else {
    value = v.expect.find("command");
    if (value == nullptr) return *why = "expect has no command", "";
    ControlCommand c;
    e = host::commandFromJson(*value, &c, why);
    bytes.resize(kCommandBytesMax);
    if (e.ok()) bytes.resize(commandEncode(c, bytes.data(), bytes.size()));
  }
  if (!e.ok()) return *why += std::string(" (") + frameResultName(e.result) + ")", "";
  return host::hexEncode(bytes);
}

// Reads its file when it runs, so a missing file fails exactly this vector's test.
class VectorTest : public ::testing::Test {
 public:
  explicit VectorTest(std::string name) : name_(std::move(name)) {}

  void TestBody() override {
    std::string error;
    ASSERT_TRUE(loadVector(name_, &v_, &error)) << error;
    // The vector agrees with itself, and our canonical writer agrees with Python's.
    EXPECT_EQ(host::jsonCanonical(v_.expect), v_.expect_line) << "expect and expect_line differ";
    const std::string answer = host::testeeAnswer(v_.kind + ":" + v_.hex);
    EXPECT_EQ(answer, v_.expect_line) << "decoding " << v_.name;
    // The hand-ordered writer really is sorted: re-sorting changes nothing.
    Json parsed;
    std::string why;
    ASSERT_TRUE(host::jsonParse(answer, &parsed, &why)) << why;
    EXPECT_EQ(host::jsonCanonical(parsed), answer);
    if (v_.roundtrip) {
      why.clear();
      EXPECT_EQ(encodeExpected(v_, &why), v_.hex) << "encoding the expected value of " << v_.name << ": " << why;
    }
  }

 private:
  std::string name_;
  Vector v_;
};

class MissingVectorsTest : public ::testing::Test {
 public:
  explicit MissingVectorsTest(std::string error) : error_(std::move(error)) {}
  void TestBody() override { FAIL() << error_; }

 private:
  std::string error_;
};

}  // namespace

void registerVectorTests() {
  std::vector<std::string> names;
  std::string error;
  if (!loadVectorNames(&names, &error)) {
    ::testing::RegisterTest("Vectors", "Index", nullptr, nullptr, __FILE__, __LINE__,
                            [error]() -> ::testing::Test* { return new MissingVectorsTest(error); });
    return;
  }
  for (const std::string& name : names) {
    ::testing::RegisterTest("Vectors", name.c_str(), nullptr, nullptr, __FILE__, __LINE__,
                            [name]() -> ::testing::Test* { return new VectorTest(name); });
  }
}

// The index promises what issue 2 asks for; a shrunken vector set fails here.
TEST(VectorIndex, HasEnoughValidAndInvalidVectorsOfEveryKind) {
  std::vector<Vector> vectors;
  std::string error;
  ASSERT_TRUE(loadVectors(&vectors, &error)) << error;
  int valid = 0, invalid = 0, roundtrip = 0;
  std::map<std::string, int> kinds;
  for (const Vector& v : vectors) {
    const Json* ok = v.expect.find("ok");
    ASSERT_NE(ok, nullptr) << v.name;
    (ok->boolean ? valid : invalid) += 1;
    roundtrip += v.roundtrip ? 1 : 0;
    kinds[v.kind] += 1;
  }
  EXPECT_GE(valid, 25);
  EXPECT_GE(invalid, 12);
  EXPECT_GT(roundtrip, 0);
  for (const char* kind : {"log", "legacy", "status", "command"}) EXPECT_GT(kinds[kind], 0) << kind;
}

}  // namespace test
}  // namespace frame_spec
}  // namespace moladis

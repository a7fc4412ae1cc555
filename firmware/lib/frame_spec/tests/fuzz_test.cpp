// Seeded random input: every decoder answers with a typed result, never a crash (this binary
// runs under ASan and UBSan), and a decoded session re-encodes to the same samples.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "test_support.h"

namespace moladis {
namespace frame_spec {
namespace test {
namespace {

using host::Bytes;
using host::Json;

constexpr uint32_t kSeed = 20261213;
const char* const kKinds[] = {"log", "legacy", "status", "command"};

std::set<std::string> specErrorCodes() {
  Json spec;
  std::set<std::string> out;
  if (!loadJson(specPath("spec.json"), &spec)) return out;
  for (const Json& c : spec.find("error_codes")->items) out.insert(c.text);
  return out;
}

// Checks one answer; returns the decoded session JSON (logs only) or "".
void checkAnswer(const std::string& kind, const Bytes& input, const std::set<std::string>& codes) {
  const std::string answer = host::testeeAnswer(kind + ":" + host::hexEncode(input));
  Json j;
  std::string why;
  ASSERT_TRUE(host::jsonParse(answer, &j, &why)) << answer;
  ASSERT_EQ(host::jsonCanonical(j), answer) << "answers are canonical";
  const Json* ok = j.find("ok");
  ASSERT_TRUE(ok != nullptr && ok->kind == Json::Kind::Bool) << answer;
  if (!ok->boolean) {
    const Json* error = j.find("error");
    const Json* offset = j.find("offset");
    ASSERT_TRUE(error && offset) << answer;
    ASSERT_TRUE(codes.count(error->text)) << "untyped error " << answer;
    ASSERT_NE(error->text, "bad_hex");
    ASSERT_LE(offset->magnitude, input.size()) << answer;
    return;
  }
  if (kind != "log") return;
  // Re-encode canonically: same header and samples (the framing, hence CRC and transport, may differ).
  host::Session s, again;
  ASSERT_TRUE(host::decodeLog(input, &s).ok());
  Bytes log;
  ASSERT_TRUE(host::encodeLog(s, s.chunk_bytes, &log).ok()) << answer;
  ASSERT_TRUE(host::decodeLog(log, &again).ok());
  for (host::Session* x : {&s, &again}) x->end.crc32 = 0, x->notifications = 0;
  ASSERT_EQ(host::sessionJson(again), host::sessionJson(s));
}

class Mutator {
 public:
  explicit Mutator(uint32_t seed) : rng_(seed) {}

  size_t below(size_t n) { return n == 0 ? 0 : std::uniform_int_distribution<size_t>(0, n - 1)(rng_); }

  Bytes mutate(const Bytes& in, const Bytes& other) {
    Bytes b = in;
    switch (below(6)) {
      case 0:  // bit flips
        for (size_t k = 0, n = 1 + below(3); k < n && !b.empty(); ++k) b[below(b.size())] ^= static_cast<uint8_t>(1u << below(8));
        break;
      case 1:  // truncation
        b.resize(below(b.size() + 1));
        break;
      case 2: {  // splice with another input
        const size_t i = below(b.size() + 1), j = below(other.size() + 1);
        b.resize(i);
        b.insert(b.end(), other.begin() + static_cast<long>(j), other.end());
        break;
      }
      case 3:  // byte set to an edge value
        if (!b.empty()) b[below(b.size())] = static_cast<uint8_t>(std::vector<int>{0, 1, 2, 3, 4, 0x7F, 0x80, 0xF4, 0xFF}[below(9)]);
        break;
      case 4: {  // swap two 22-byte windows (moves records around)
        if (b.size() >= 44) {
          const size_t i = below(b.size() - 22), j = below(b.size() - 22);
          for (size_t k = 0; k < 22; ++k) std::swap(b[i + k], b[(j + k) % b.size()]);
        }
        break;
      }
      default:  // random bytes
        b.resize(below(300));
        for (uint8_t& x : b) x = static_cast<uint8_t>(below(256));
    }
    return b;
  }

 private:
  std::mt19937 rng_;
};

TEST(Fuzz, MutatedVectorsGiveTypedResults) {
  const std::set<std::string> codes = specErrorCodes();
  ASSERT_EQ(codes.size(), 20u);
  std::vector<Vector> vectors;
  std::string error;
  ASSERT_TRUE(loadVectors(&vectors, &error)) << error;
  std::vector<Bytes> inputs;
  for (const Vector& v : vectors) {
    Bytes b;
    ASSERT_TRUE(host::hexDecode(v.hex, &b)) << v.name;
    inputs.push_back(b);
  }
  Mutator m(kSeed);
  int decoded_ok = 0;
  // 5000: with the high-g vectors about 1 in 80 mutations still decodes; 4000 left ~49.
  for (int i = 0; i < 5000; ++i) {
    const Bytes input = m.mutate(inputs[m.below(inputs.size())], inputs[m.below(inputs.size())]);
    const std::string kind = kKinds[m.below(4)];
    checkAnswer(kind, input, codes);
    if (::testing::Test::HasFatalFailure()) FAIL() << "iteration " << i << " kind " << kind << " input " << host::hexEncode(input);
    decoded_ok += host::testeeAnswer(kind + ":" + host::hexEncode(input)).find("\"ok\":true") != std::string::npos;
  }
  // The loop must reach the success path too, or the re-encode check would be vacuous.
  EXPECT_GT(decoded_ok, 50);
}

TEST(Fuzz, RandomStreamsBehindValidFramingReachTheFrameChecks) {
  // Random stream bytes cut into well-formed records, so step 5 of SPEC 5.1 gets exercised.
  const std::set<std::string> codes = specErrorCodes();
  Mutator m(kSeed + 1);
  std::set<std::string> seen;
  const host::Session s = makeSession(30, true, 3, 77);
  Bytes good;
  ASSERT_TRUE(host::encodeLog(s, 18, &good).ok());
  host::Session decoded;
  ASSERT_TRUE(host::decodeLog(good, &decoded).ok());
  for (int i = 0; i < 3000; ++i) {
    // Start from a real stream and damage a few stream bytes, keeping records intact.
    Bytes log = good;
    for (size_t k = 0, n = 1 + m.below(3); k < n; ++k) {
      const size_t rec = m.below(log.size() / 20);
      const size_t at = rec * 20 + 4 + m.below(16);  // stream bytes of full records only
      if (at < log.size()) log[at] = static_cast<uint8_t>(m.below(256));
    }
    checkAnswer("log", log, codes);
    if (::testing::Test::HasFatalFailure()) FAIL() << "iteration " << i;
    host::Session out;
    seen.insert(frameResultName(host::decodeLog(log, &out).result));
  }
  EXPECT_TRUE(seen.count("crc_mismatch"));
  EXPECT_GE(seen.size(), 4u) << "mutations should reach several distinct frame checks";
}

}  // namespace
}  // namespace test
}  // namespace frame_spec
}  // namespace moladis

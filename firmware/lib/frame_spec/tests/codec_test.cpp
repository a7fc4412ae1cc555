// The rest of the codec: tables against spec.json, CRC-32, the decoder's workspace, status,
// commands, legacy, and the testee's line handling.
#include <gtest/gtest.h>

#include <memory>

#include "test_support.h"

namespace moladis {
namespace frame_spec {
namespace test {
namespace {

using host::Bytes;
using host::Json;

Json specJson() {
  Json j;
  loadJson(specPath("spec.json"), &j);
  return j;
}

TEST(SpecTables, ErrorCodesMatchSpecJsonOneToOne) {
  const Json spec = specJson();
  const Json* codes = spec.find("error_codes");
  ASSERT_NE(codes, nullptr);
  ASSERT_EQ(codes->items.size(), static_cast<size_t>(FrameResult::BadHex));
  for (size_t i = 0; i < codes->items.size(); ++i) {
    const FrameResult r = static_cast<FrameResult>(i + 1);
    EXPECT_EQ(frameResultName(r), codes->items[i].text);
    FrameResult back = FrameResult::Ok;
    ASSERT_TRUE(frameResultFromName(codes->items[i].text.c_str(), &back));
    EXPECT_EQ(back, r);
  }
  EXPECT_STREQ(frameResultName(FrameResult::Ok), "ok");
}

TEST(SpecTables, NamesAndNumbersMatchSpecJson) {
  const Json spec = specJson();
  const Json* models = spec.find("sensor_models");
  ASSERT_NE(models, nullptr);
  for (const auto& m : models->members) {
    EXPECT_EQ(sensorModelFromName(m.first.c_str()), m.second.magnitude) << m.first;
    EXPECT_EQ(sensorModelName(static_cast<uint8_t>(m.second.magnitude)), m.first);
  }
  const Json* status = spec.find("status");
  ASSERT_NE(status, nullptr);
  const Json* states = status->find("states");
  const Json* results = status->find("results");
  ASSERT_TRUE(states && results);
  for (size_t i = 0; i < states->items.size(); ++i) EXPECT_EQ(deviceStateName(static_cast<uint8_t>(i)), states->items[i].text);
  for (size_t i = 0; i < results->items.size(); ++i) EXPECT_EQ(commandResultName(static_cast<uint8_t>(i)), results->items[i].text);
  EXPECT_EQ(deviceStateName(8), nullptr);
  EXPECT_EQ(commandResultName(8), nullptr);
  const Json* commands = spec.find("commands");
  ASSERT_NE(commands, nullptr);
  for (const auto& c : commands->members) {
    const Json* op = c.second.find("op");
    ASSERT_NE(op, nullptr);
    EXPECT_EQ(commandOpName(static_cast<uint8_t>(op->magnitude)), c.first);
  }
  const Json* header = spec.find("session_header");
  ASSERT_NE(header, nullptr);
  EXPECT_EQ(header->find("body_bytes")->magnitude, kHeaderBodyBytes);
  EXPECT_EQ(spec.find("status")->find("bytes")->magnitude, kStatusBytesV2);
  EXPECT_EQ(spec.find("vault")->find("status_v3")->find("bytes")->magnitude, kStatusBytes) << "the device writes v3";
  for (const char* section : {"vault", "signed_captures"}) {  // each section's own commands table
    for (const auto& c : spec.find(section)->find("commands")->members) {
      EXPECT_EQ(commandOpName(static_cast<uint8_t>(c.second.find("op")->magnitude)), c.first) << section;
    }
  }
  EXPECT_EQ(commandBytes(kSetSecretOp), 1 + 4 + kDeviceSecretBytes) << "set_secret keeps op 0x10 and 37 bytes";
  EXPECT_EQ(spec.find("signed_captures")->find("frame_type")->magnitude, static_cast<uint8_t>(FrameType::Signature));
  EXPECT_EQ(spec.find("transport")->find("record_length_max")->magnitude, kRecordLengthMax);
}

TEST(Crc32, MatchesZlibCheckValueInOnePieceAndIncrementally) {
  const uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc32(check, sizeof check), 0xCBF43926u);
  Crc32 crc;
  crc.update(check, 4);
  crc.update(check + 4, 5);
  EXPECT_EQ(crc.value(), 0xCBF43926u);
  EXPECT_EQ(crc32(check, 0), 0u);
}

Bytes record(std::initializer_list<uint8_t> value) {
  Bytes out{static_cast<uint8_t>(value.size()), 0};
  out.insert(out.end(), value.begin(), value.end());
  return out;
}

class NullVisitor : public SessionVisitor {};

TEST(LogDecoder, ReusedWorkspaceGivesTheSameAnswers) {
  std::unique_ptr<uint32_t[]> slots(new uint32_t[kSeqSlotsFull]);
  LogDecoder decoder(slots.get(), kSeqSlotsFull);
  NullVisitor v;
  Bytes gap = record({5, 0, 1});  // seq 5 alone: 0..4 missing
  Bytes dup = record({0, 0, 1});
  const Bytes dup2 = record({0, 0, 2});
  dup.insert(dup.end(), dup2.begin(), dup2.end());
  for (int round = 0; round < 2; ++round) {
    LogDecodeResult r = decoder.decode(gap.data(), gap.size(), v);
    EXPECT_EQ(r.error.result, FrameResult::SequenceGap);
    EXPECT_EQ(r.error.offset, 0u);
    r = decoder.decode(dup.data(), dup.size(), v);
    EXPECT_EQ(r.error.result, FrameResult::DuplicateSequence);
    EXPECT_EQ(r.error.offset, 5u);
  }
}

TEST(LogDecoder, SmallWorkspaceSaysSoInsteadOfOverrunning) {
  uint32_t slots[4];
  LogDecoder decoder(slots, 4);
  NullVisitor v;
  const Bytes log = record({4, 0, 1});
  const LogDecodeResult r = decoder.decode(log.data(), log.size(), v);
  EXPECT_EQ(r.error.result, FrameResult::CapacityExceeded);
  EXPECT_STREQ(frameResultName(r.error.result), "capacity_exceeded");
}

TEST(LogDecoder, VisitorSeesSamplesInOrder) {
  const host::Session s = makeSession(50, false, 5, 11);
  Bytes log;
  ASSERT_TRUE(host::encodeLog(s, 18, &log).ok());
  struct Counting : SessionVisitor {
    uint32_t raw = 0, traj = 0, headers = 0, ends = 0;
    bool ordered = true;
    void onHeader(const SessionHeader&) override { ++headers; }
    void onRawSample(uint32_t i, const RawSample&) override { ordered = ordered && i == raw++; }
    void onTrajectorySample(uint32_t i, const TrajectorySample&) override { ordered = ordered && i == traj++; }
    void onEnd(const SessionEnd&) override { ++ends; }
  } visitor;
  std::unique_ptr<uint32_t[]> slots(new uint32_t[kSeqSlotsFull]);
  LogDecoder decoder(slots.get(), kSeqSlotsFull);
  const LogDecodeResult r = decoder.decode(log.data(), log.size(), visitor);
  ASSERT_TRUE(r.error.ok());
  EXPECT_EQ(visitor.headers, 1u);
  EXPECT_EQ(visitor.raw, 50u);
  EXPECT_EQ(visitor.traj, 10u);
  EXPECT_EQ(visitor.ends, 1u);
  EXPECT_TRUE(visitor.ordered);
}

TEST(Status, Version1EncodeDecodeAndErrors) {
  DeviceStatus st{1, static_cast<uint8_t>(DeviceState::Transferring), 87, {1, 2, 3}, 247, 2, 41,
                  static_cast<uint8_t>(CommandResult::MtuChanged), 2345, 0, 0, 0, 0, 0};
  uint8_t b[kStatusBytes];
  ASSERT_EQ(statusEncode(st, b), kStatusBytesV1);
  DeviceStatus back{};
  ASSERT_TRUE(statusDecode(b, kStatusBytesV1, &back).ok());
  EXPECT_EQ(host::statusJson(back), host::statusJson(st));
  EXPECT_EQ(host::statusJson(back),
            "{\"battery_pct\":87,\"captures_held\":2,\"firmware\":\"1.2.3\",\"last_peak_speed_cmps\":2345,"
            "\"last_result\":\"mtu_changed\",\"mtu\":247,\"oldest_capture_id\":41,\"state\":\"transferring\","
            "\"status_version\":1}");
  EXPECT_EQ(statusDecode(b, 13, &back).result, FrameResult::BadLength);
  EXPECT_EQ(statusDecode(b, 0, &back).result, FrameResult::BadLength);
  b[1] = 8;
  FrameError e = statusDecode(b, kStatusBytesV1, &back);
  EXPECT_EQ(e.result, FrameResult::BadField);
  EXPECT_EQ(e.offset, 1u);
  b[1] = 0;
  b[11] = 8;
  e = statusDecode(b, kStatusBytesV1, &back);
  EXPECT_EQ(e.offset, 11u);
  b[0] = 4;
  EXPECT_EQ(statusDecode(b, kStatusBytesV1, &back).result, FrameResult::UnknownVersion);
  b[0] = 2;  // version 2 in 14 bytes: the length of that version is wrong
  EXPECT_EQ(statusDecode(b, kStatusBytesV1, &back).result, FrameResult::BadLength);
}

TEST(Status, Version2CarriesImuHighGAndHeap) {
  DeviceStatus st{2, static_cast<uint8_t>(DeviceState::Ready), 60, {2, 1, 0}, 185, 1, 7,
                  static_cast<uint8_t>(CommandResult::Ok), 2410, static_cast<uint8_t>(StatusImu::Bmi270Bmm150),
                  static_cast<uint8_t>(StatusHighG::Adxl375), 28672, 0, 0};
  uint8_t b[kStatusBytesV2];
  ASSERT_EQ(statusEncode(st, b), kStatusBytesV2);
  EXPECT_EQ(b[14], 2);
  EXPECT_EQ(b[15], 1);
  EXPECT_EQ(b[16] | (b[17] << 8), 28672);
  DeviceStatus back{};
  ASSERT_TRUE(statusDecode(b, sizeof b, &back).ok());
  EXPECT_EQ(host::statusJson(back),
            "{\"battery_pct\":60,\"captures_held\":1,\"firmware\":\"2.1.0\",\"free_heap_bytes\":28672,"
            "\"highg\":\"ADXL375\",\"imu\":\"BMI270_BMM150\",\"last_peak_speed_cmps\":2410,\"last_result\":\"ok\","
            "\"mtu\":185,\"oldest_capture_id\":7,\"state\":\"ready\",\"status_version\":2}");
  b[14] = 3;
  FrameError e = statusDecode(b, sizeof b, &back);
  EXPECT_EQ(e.result, FrameResult::BadField);
  EXPECT_EQ(e.offset, 14u);
  b[14] = 0;
  b[15] = 3;
  EXPECT_EQ(statusDecode(b, sizeof b, &back).offset, 15u);
  b[0] = 1;  // version 1 in 18 bytes
  EXPECT_EQ(statusDecode(b, sizeof b, &back).result, FrameResult::BadLength);
  st.status_version = 4;
  uint8_t wide[kStatusBytes];
  EXPECT_EQ(statusEncode(st, wide), 0u);
  EXPECT_EQ(freeHeapField(70000), 0xFFFF);
  EXPECT_EQ(freeHeapField(31000), 31000);
}

TEST(Status, Version3CarriesModeAndVault) {
  DeviceStatus st{3, static_cast<uint8_t>(DeviceState::Idle), 60, {2, 2, 0}, 247, 24, 40,
                  static_cast<uint8_t>(CommandResult::Ok), 2210, static_cast<uint8_t>(StatusImu::Lsm9ds1),
                  0, 24576, spec::kVaultFlagContinuous | spec::kVaultFlagFull, 24};
  uint8_t b[kStatusBytes];
  ASSERT_EQ(statusEncode(st, b), 20u) << "one notification at the minimum MTU";
  EXPECT_EQ(b[18], 3);
  EXPECT_EQ(b[19], 24);
  DeviceStatus back{};
  ASSERT_TRUE(statusDecode(b, sizeof b, &back).ok());
  EXPECT_EQ(host::statusJson(back),
            "{\"battery_pct\":60,\"captures_held\":24,\"firmware\":\"2.2.0\",\"free_heap_bytes\":24576,"
            "\"highg\":\"none\",\"imu\":\"LSM9DS1\",\"last_peak_speed_cmps\":2210,\"last_result\":\"ok\","
            "\"mode\":\"continuous\",\"mtu\":247,\"oldest_capture_id\":40,\"state\":\"idle\",\"status_version\":3,"
            "\"vault_capacity\":24,\"vault_full\":true,\"vault_storage_error\":false}");
  b[18] = 8;  // an unknown flag
  EXPECT_EQ(statusDecode(b, sizeof b, &back).offset, 18u);
  EXPECT_EQ(statusDecode(b, 18, &back).result, FrameResult::BadLength) << "version 3 in a version-2 length";
}

TEST(ThrowSummary, RoundTripsAndRefusesFlagsThatDisagree) {
  const ThrowSummary s{spec::kSummaryVersion, true, 41, 1766534400123ull, 2287, 2250, 2331, 2142};
  uint8_t b[kThrowSummaryBytes];
  ASSERT_EQ(throwSummaryEncode(s, b), 20u);
  EXPECT_EQ(b[1], spec::kSummaryFlagDetected | spec::kSummaryFlagHasInterval);
  ThrowSummary back{};
  ASSERT_TRUE(throwSummaryDecode(b, sizeof b, &back).ok());
  EXPECT_EQ(host::throwSummaryJson(back), host::throwSummaryJson(s));
  b[1] = spec::kSummaryFlagDetected;  // bounds present, flag clear
  EXPECT_EQ(throwSummaryDecode(b, sizeof b, &back).result, FrameResult::BadField);
  EXPECT_EQ(throwSummaryDecode(b, 19, &back).result, FrameResult::BadLength);
  b[0] = 2;
  EXPECT_EQ(throwSummaryDecode(b, sizeof b, &back).result, FrameResult::UnknownVersion);
}

TEST(ControlCommand, EveryOpRoundTripsAndWrongLengthsAreRefused) {
  const ControlCommand commands[] = {
      // Fields in order: op, capture_id, from_seq, to_seq, crc32, unix_ms, key_id, secret, mode, throw_id.
      {CommandOp::StartCapture, 0, 0, 0, 0, 0, 0, {}, 0, 0},
      {CommandOp::StartTransfer, kOldestCapture, 0, 0, 0, 0, 0, {}, 0, 0},
      {CommandOp::Resend, 9, 17, kLastSeq, 0, 0, 0, {}, 0, 0}, {CommandOp::Ack, 9, 0, 0, 0xDEADBEEF, 0, 0, {}, 0, 0},
      {CommandOp::SetTime, 0, 0, 0, 0, 18446744073709551615ull, 0, {}, 0, 0},
      {CommandOp::Abort, 0, 0, 0, 0, 0, 0, {}, 0, 0},
      {CommandOp::SetSecret, 0, 0, 0, 0, 0, 7, {1, 2, 3, 250}, 0, 0},  // signed captures (SPEC 13)
      {CommandOp::SetMode, 0, 0, 0, 0, 0, 0, {}, 1, 0}, {CommandOp::DeleteThrow, 0, 0, 0, 0, 0, 0, {}, 0, 0xFFFE},
      {CommandOp::ListHeld, 0, 0, 0, 0, 0, 0, {}, 0, 0},
  };
  for (const ControlCommand& c : commands) {
    uint8_t b[kCommandBytesMax + 1];
    const size_t n = commandEncode(c, b, sizeof b);
    ASSERT_EQ(n, commandBytes(static_cast<uint8_t>(c.op)));
    ControlCommand back;
    ASSERT_TRUE(commandDecode(b, n, &back).ok());
    EXPECT_EQ(host::commandJson(back), host::commandJson(c));
    EXPECT_EQ(commandDecode(b, n + 1, &back).result, FrameResult::BadLength);
    if (n > 1) {
      EXPECT_EQ(commandDecode(b, n - 1, &back).result, FrameResult::BadLength);
    }
  }
  ControlCommand c;
  EXPECT_EQ(commandDecode(nullptr, 0, &c).result, FrameResult::BadLength);
  const uint8_t unknown[] = {0x07, 0, 0};
  EXPECT_EQ(commandDecode(unknown, sizeof unknown, &c).result, FrameResult::UnknownCommand);
  uint8_t small[2];
  EXPECT_EQ(commandEncode(commands[2], small, sizeof small), 0u) << "too small a buffer is refused";
}

TEST(Legacy, EncodesAsDtostrfAndRefusesWideValues) {
  uint8_t f[kLegacyFrameBytes];
  ASSERT_TRUE(legacyFrameEncode(LegacySample{-50, 123, 9999, 0}, f).ok());
  EXPECT_EQ(std::string(f, f + sizeof f), "-0.50 1.2399.99 0.00");
  LegacySample back{};
  ASSERT_TRUE(legacyFrameDecode(f, sizeof f, &back).ok());
  EXPECT_EQ(back.x_cm, -50);
  EXPECT_EQ(back.z_cm, 9999);
  ASSERT_TRUE(legacyFrameEncode(LegacySample{-999, 0, 0, 0}, f).ok());
  EXPECT_EQ(std::string(f, f + 5), "-9.99");
  FrameError e = legacyFrameEncode(LegacySample{0, -1000, 0, 0}, f);
  EXPECT_EQ(e.result, FrameResult::ValueOutOfRange);
  EXPECT_EQ(e.offset, 1u);
  EXPECT_EQ(legacyFrameEncode(LegacySample{0, 0, 0, 10000}, f).result, FrameResult::ValueOutOfRange);
}

TEST(Legacy, SixCharacterNegativeIsMalformedAtTheShiftedField) {
  const std::string frame = "-12.34 1.00 2.00 3.0";  // the thesis bug: 6 chars shift the rest
  LegacySample s;
  const FrameError e = legacyFrameDecode(reinterpret_cast<const uint8_t*>(frame.data()), frame.size(), &s);
  EXPECT_EQ(e.result, FrameResult::LegacyMalformed);
  EXPECT_EQ(e.offset, 0u);
  const std::string ok = "-0.00  .1x";
  EXPECT_EQ(legacyFrameDecode(reinterpret_cast<const uint8_t*>(ok.data()), ok.size(), &s).result,
            FrameResult::LegacyBadLength);
}

TEST(Testee, LineFormsFollowSpecSection10) {
  const std::string bad_hex = "{\"error\":\"bad_hex\",\"offset\":0,\"ok\":false}";
  EXPECT_EQ(host::testeeAnswer(""), "{\"error\":\"empty_log\",\"offset\":0,\"ok\":false}");
  EXPECT_EQ(host::testeeAnswer("log:"), "{\"error\":\"empty_log\",\"offset\":0,\"ok\":false}");
  EXPECT_EQ(host::testeeAnswer("legacy:"), "{\"error\":\"empty_log\",\"offset\":0,\"ok\":false}");
  EXPECT_EQ(host::testeeAnswer("status:"), "{\"error\":\"bad_length\",\"offset\":0,\"ok\":false}");
  EXPECT_EQ(host::testeeAnswer("command:"), "{\"error\":\"bad_length\",\"offset\":0,\"ok\":false}");
  EXPECT_EQ(host::testeeAnswer("command:06"), "{\"command\":{\"op\":\"abort\"},\"ok\":true}");
  EXPECT_EQ(host::testeeAnswer("command:0AFF"), "{\"error\":\"unknown_command\",\"offset\":0,\"ok\":false}")
      << "upper-case hex is hex";
  for (const char* line : {"LOG:00", "log:0", "log:00\r", "log: 00", "log:0g", "foo:00", "log:00:00", "\xff"}) {
    EXPECT_EQ(host::testeeAnswer(line), bad_hex) << line;
  }
}

TEST(Testee, EncodeModeWritesTheCanonicalLog) {
  const host::Session s = makeSession(20, true, 2, 5);
  Bytes log;
  ASSERT_TRUE(host::encodeLog(s, 18, &log).ok());
  host::Session decoded;
  ASSERT_TRUE(host::decodeLog(log, &decoded).ok());
  const std::string session = host::sessionJson(decoded);
  EXPECT_EQ(host::testeeEncode("{\"chunk_bytes\":18,\"session\":" + session + "}"), host::hexEncode(log));
  // A different chunk size gives a different cut of the same stream.
  const std::string other = host::testeeEncode("{\"chunk_bytes\":242,\"session\":" + session + "}");
  Bytes other_log;
  ASSERT_TRUE(host::hexDecode(other, &other_log));
  host::Session again;
  ASSERT_TRUE(host::decodeLog(other_log, &again).ok());
  EXPECT_EQ(again.chunk_bytes, 242u);
  EXPECT_EQ(again.raw.size(), 20u);

  std::string too_slow = session;
  const size_t at = too_slow.find("\"raw\":[[0,");
  ASSERT_NE(at, std::string::npos);
  too_slow.replace(at, 10, "\"raw\":[[70000,");
  EXPECT_EQ(host::testeeEncode("{\"chunk_bytes\":18,\"session\":" + too_slow + "}"),
            "{\"error\":\"value_out_of_range\",\"offset\":0,\"ok\":false}");
  EXPECT_EQ(host::testeeEncode("{\"chunk_bytes\":243,\"session\":" + session + "}"),
            "{\"error\":\"value_out_of_range\",\"offset\":0,\"ok\":false}");
  EXPECT_EQ(host::testeeEncode("not json"), "{\"error\":\"bad_field\",\"offset\":0,\"ok\":false}");
}

TEST(Json, ParsesAndWritesCanonically) {
  Json j;
  std::string why;
  ASSERT_TRUE(host::jsonParse(" {\"b\":[1,-0,-5,18446744073709551615],\"a\":\"x\\u00e9\\n\",\"_\":true} ", &j, &why)) << why;
  EXPECT_EQ(host::jsonCanonical(j), "{\"_\":true,\"a\":\"x\xc3\xa9\\n\",\"b\":[1,0,-5,18446744073709551615]}");
  EXPECT_FALSE(host::jsonParse("{\"a\":1,}", &j, &why));
  EXPECT_NE(why.find("expected"), std::string::npos) << why;
  int64_t v = 0;
  ASSERT_TRUE(host::jsonParse("-32768", &j, &why));
  EXPECT_TRUE(j.toInt64(-32768, 32767, &v));
  EXPECT_EQ(v, -32768);
  ASSERT_TRUE(host::jsonParse("-32769", &j, &why));
  EXPECT_FALSE(j.toInt64(-32768, 32767, &v));
}

}  // namespace
}  // namespace test
}  // namespace frame_spec
}  // namespace moladis

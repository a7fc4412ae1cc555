// The session vault (session_vault.h) and its lossless window codec (window_codec.h): round trips,
// >= 20 throws kept, oldest first, full without overwriting, and a power cut at every flash step.
#include <gtest/gtest.h>
#include <math.h>
#include <string.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "moladis/core/capture_vault.h"
#include "moladis/core/session_vault.h"
#include "moladis/core/window_codec.h"

namespace moladis {
namespace core {
namespace {

constexpr uint32_t kWindowSamples = 2142;   // 4.5 s at 476 Hz
constexpr uint32_t kRegionBytes = 20480;    // 5 nRF52840 pages of 4 KB per throw
constexpr uint8_t kRegions = 22;

// NOR flash in regions. Every erase and every block program is one "step"; a power cut before
// step `cut_at` stops the world: that step and all later ones do nothing (an erase cut halfway
// leaves the first half erased and the rest as it was, like a real interrupted page erase).
class NorFlash final : public CaptureVault {
 public:
  NorFlash(uint8_t regions, uint32_t bytes) : mem(regions, std::vector<uint8_t>(bytes, 0x00)), bytes_(bytes) {}
  uint32_t regionBytes() const override { return bytes_; }
  bool erase(uint8_t r) override {
    if (!step() || r >= mem.size()) {
      if (r < mem.size() && cut_now_) std::fill(mem[r].begin(), mem[r].begin() + bytes_ / 2, 0xFF);
      return false;
    }
    std::fill(mem[r].begin(), mem[r].end(), 0xFF);
    ++erases[r];
    return true;
  }
  bool program(uint8_t r, uint32_t off, const uint8_t* data, uint32_t len) override {
    EXPECT_EQ(off % kVaultBlockBytes, 0u);
    EXPECT_EQ(len, kVaultBlockBytes);
    if (!step() || r >= mem.size() || off + len > bytes_) return false;
    for (uint32_t i = 0; i < len; ++i) mem[r][off + i] &= data[i];
    return true;
  }
  bool read(uint8_t r, uint32_t off, uint8_t* out, uint32_t len) override {
    if (r >= mem.size() || off + len > bytes_) return false;
    memcpy(out, mem[r].data() + off, len);
    return true;
  }
  std::vector<std::vector<uint8_t>> mem;
  std::vector<int> erases = std::vector<int>(kSessionVaultRegionsMax, 0);
  long steps = 0;
  long cut_at = -1;  // step index at which power is lost; -1 = never

 private:
  bool step() {
    cut_now_ = cut_at >= 0 && steps == cut_at;
    if (cut_at >= 0 && steps >= cut_at) {
      ++steps;
      return false;
    }
    ++steps;
    return true;
  }
  uint32_t bytes_;
  bool cut_now_ = false;
};

// A deterministic throw-shaped window with datasheet-level noise (LSM9DS1 at 16 g / 2000 dps:
// gyro ~1.2 dps rms = 17 counts, accel ~3 mg rms = 4 counts), 476 Hz with 12 us jitter.
std::vector<PackedSample> noisyThrow(uint32_t seed, uint32_t n = kWindowSamples) {
  uint32_t state = seed * 2654435761u + 12345u;
  auto gauss = [&state]() {
    double s = 0;
    for (int i = 0; i < 12; ++i) {
      state = state * 1664525u + 1013904223u;
      s += (state >> 8) / 16777216.0;
    }
    return s - 6.0;
  };
  std::vector<PackedSample> out(n);
  for (uint32_t i = 0; i < n; ++i) {
    const double t = i / 476.0;
    const double turn = (t > 1.2 && t < 3.4) ? sin(M_PI * (t - 1.2) / 2.2) : 0.0;
    const double w = 1600.0 * turn * turn;                   // dps about z, up to 1600
    const double wr = w * M_PI / 180.0;
    const double ac = wr * wr * 0.75 / 9.80665;               // centripetal, g
    auto counts = [](double v) { return static_cast<int16_t>(v > 32767 ? 32767 : v < -32768 ? -32768 : lround(v)); };
    PackedSample& s = out[i];
    s.dt_us = static_cast<uint16_t>(i == 0 ? 0 : 2101 + lround(gauss() * 12.0));
    s.accel[0] = counts(-ac / 0.000732 + gauss() * 4);
    s.accel[1] = counts(0.3 * turn / 0.000732 + gauss() * 4);
    s.accel[2] = counts(cos(turn) / 0.000732 + gauss() * 4);
    s.gyro[0] = counts(120.0 * turn * sin(9 * t) / 0.07 + gauss() * 17);
    s.gyro[1] = counts(-80.0 * turn / 0.07 + gauss() * 17);
    s.gyro[2] = counts(w / 0.07 + gauss() * 17);
    s.mag[0] = counts(1500 * cos(0.1 * t * w / 100) + gauss() * 3);
    s.mag[1] = counts(800 * sin(0.1 * t * w / 100) + gauss() * 3);
    s.mag[2] = counts(-2500 + gauss() * 3);
  }
  return out;
}

// noisyThrow is slow under the sanitizers: each id is built once.
const std::vector<PackedSample>& cachedThrow(uint16_t id) {
  static std::vector<std::vector<PackedSample>> cache(1024);
  if (cache[id % 1024].empty()) cache[id % 1024] = noisyThrow(id);
  return cache[id % 1024];
}

bool same(const PackedSample& a, const PackedSample& b) { return memcmp(&a, &b, sizeof a) == 0; }

uint32_t countSame(const std::vector<PackedSample>& a, const std::vector<PackedSample>& b) {
  uint32_t n = 0;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) n += same(a[i], b[i]) ? 1 : 0;
  return n;
}

TEST(WindowCodec, NoisyThrowRoundTripsLosslesslyAndCompresses) {
  const auto w = noisyThrow(1);
  std::vector<uint8_t> coded(windowEncodedBytesMax(kWindowSamples));
  const auto t0 = std::chrono::steady_clock::now();
  const uint32_t bytes = windowEncode(w.data(), kWindowSamples, coded.data(), static_cast<uint32_t>(coded.size()));
  const auto t1 = std::chrono::steady_clock::now();
  ASSERT_GT(bytes, 0u);
  std::vector<PackedSample> back(kWindowSamples);
  ASSERT_TRUE(windowDecode(coded.data(), bytes, back.data(), kWindowSamples));
  const auto t2 = std::chrono::steady_clock::now();
  EXPECT_EQ(countSame(w, back), kWindowSamples) << "lossless: every sample comes back bit for bit";
  const uint32_t raw = kWindowSamples * static_cast<uint32_t>(sizeof(PackedSample));
  printf("window codec, 4.5 s noisy throw with mag: raw %u B -> %u B (%.1f %%, %.2f B/sample); host encode %.2f ms, "
         "decode %.2f ms\n", raw, bytes, 100.0 * bytes / raw, static_cast<double>(bytes) / kWindowSamples,
         std::chrono::duration<double, std::milli>(t1 - t0).count(), std::chrono::duration<double, std::milli>(t2 - t1).count());
  EXPECT_LT(bytes, kRegionBytes - 1024) << "a 4.5 s window must fit one 20 KB region with its header";
}

TEST(WindowCodec, RealRecordedImuDataRoundTrips) {
  // x-io's walking recording (bench/data/xio-gait, a real IMU) quantised as the LSM9DS1 would.
  std::ifstream in(std::string(MOLADIS_REPO_ROOT) + "/bench/data/xio-gait/short_walk.csv");
  ASSERT_TRUE(in) << "expected bench/data/xio-gait/short_walk.csv";
  std::string line;
  std::getline(in, line);
  std::vector<PackedSample> w;
  double last_t = 0;
  while (std::getline(in, line) && w.size() < kWindowSamples) {
    std::stringstream ss(line);
    double v[7];
    char comma;
    ss >> v[0];
    for (int i = 1; i < 7; ++i) ss >> comma >> v[i];
    PackedSample s = {};
    s.dt_us = static_cast<uint16_t>(w.empty() ? 0 : lround((v[0] - last_t) * 1e6));
    last_t = v[0];
    for (int i = 0; i < 3; ++i) {
      s.gyro[i] = static_cast<int16_t>(lround(v[1 + i] / 0.07));
      s.accel[i] = static_cast<int16_t>(lround(v[4 + i] / 0.000732));
    }
    w.push_back(s);
  }
  ASSERT_EQ(w.size(), kWindowSamples);
  std::vector<uint8_t> coded(windowEncodedBytesMax(kWindowSamples));
  const uint32_t bytes = windowEncode(w.data(), kWindowSamples, coded.data(), static_cast<uint32_t>(coded.size()));
  ASSERT_GT(bytes, 0u);
  std::vector<PackedSample> back(kWindowSamples);
  ASSERT_TRUE(windowDecode(coded.data(), bytes, back.data(), kWindowSamples));
  EXPECT_EQ(countSame(w, back), kWindowSamples);
  printf("window codec, 2142 samples of x-io's recorded walk (no mag): %u B (%.2f B/sample)\n", bytes,
         static_cast<double>(bytes) / kWindowSamples);
}

TEST(WindowCodec, WorstCaseRandomDataStaysWithinTheBoundAndRoundTrips) {
  std::vector<PackedSample> w(kWindowSamples);
  uint32_t x = 7;
  for (auto& s : w) {
    uint16_t* p = reinterpret_cast<uint16_t*>(&s);
    for (size_t i = 0; i < sizeof s / 2; ++i) p[i] = static_cast<uint16_t>((x = x * 1103515245u + 12345u) >> 16);
  }
  w[5].accel[0] = -32768;
  w[6].accel[0] = 32767;
  std::vector<uint8_t> coded(windowEncodedBytesMax(kWindowSamples));
  const uint32_t bytes = windowEncode(w.data(), kWindowSamples, coded.data(), static_cast<uint32_t>(coded.size()));
  ASSERT_GT(bytes, 0u) << "the bound windowEncodedBytesMax is enough for noise";
  std::vector<PackedSample> back(kWindowSamples);
  ASSERT_TRUE(windowDecode(coded.data(), bytes, back.data(), kWindowSamples));
  EXPECT_EQ(countSame(w, back), kWindowSamples);
  EXPECT_EQ(windowEncode(w.data(), kWindowSamples, coded.data(), bytes - 1), 0u) << "too small a buffer is refused";
  EXPECT_FALSE(windowDecode(coded.data(), bytes / 2, back.data(), kWindowSamples)) << "cut bytes are refused";
}

frame_spec::SessionHeader headerFor(uint16_t id) {
  frame_spec::SessionHeader h = {};
  h.spec_version = 1;
  h.sensor_model = 1;
  h.capture_id = id;
  h.sample_count = kWindowSamples;
  return h;
}

struct Kept {
  SessionVault& vault;
  std::vector<uint8_t> scratch = std::vector<uint8_t>(kRegionBytes);
  VaultPut put(uint16_t id) {
    const auto& w = cachedThrow(id);
    CaptureSummary s = {};
    s.peak_speed_mps = 20.0f + id * 0.01f;
    return vault.put(id, headerFor(id), s, w.data(), kWindowSamples, scratch.data(), static_cast<uint32_t>(scratch.size()));
  }
  // Whether throw `id` reads back whole and equal to what was put.
  bool intact(uint16_t id) {
    frame_spec::SessionHeader h;
    CaptureSummary s;
    std::vector<PackedSample> back(kWindowSamples);
    if (!vault.load(id, &h, &s, back.data(), kWindowSamples, scratch.data(), static_cast<uint32_t>(scratch.size()))) return false;
    return h.capture_id == id && s.peak_speed_mps == 20.0f + id * 0.01f && countSame(cachedThrow(id), back) == kWindowSamples;
  }
};

TEST(SessionVault, KeepsTwentyTwoThrowsOldestFirstAndRefusesWhenFullWithoutOverwriting) {
  NorFlash flash(kRegions, kRegionBytes);
  SessionVault vault(flash, kRegions);
  EXPECT_EQ(vault.mount(), 0u);
  Kept k{vault};
  for (uint16_t id = 100; id < 100 + kRegions; ++id) ASSERT_EQ(k.put(id), VaultPut::Ok) << id;
  EXPECT_TRUE(vault.full());
  EXPECT_EQ(k.put(999), VaultPut::Full) << "the oldest unsynced throw is never overwritten";
  uint16_t ids[kRegions];
  ASSERT_EQ(vault.listOldestFirst(ids, kRegions), kRegions);
  for (uint8_t i = 0; i < kRegions; ++i) EXPECT_EQ(ids[i], 100 + i);
  // Sync the oldest two, then one more throw: it goes to a free region, still newest.
  EXPECT_TRUE(vault.remove(100));
  EXPECT_TRUE(vault.remove(101));
  EXPECT_FALSE(vault.remove(101)) << "already forgotten";
  ASSERT_EQ(k.put(200), VaultPut::Ok);
  SessionVault rebooted(flash, kRegions);
  ASSERT_EQ(rebooted.mount(), kRegions - 1);
  Kept r{rebooted};
  ASSERT_EQ(rebooted.listOldestFirst(ids, kRegions), kRegions - 1);
  EXPECT_EQ(ids[0], 102);
  EXPECT_EQ(ids[kRegions - 2], 200);
  for (uint8_t i = 0; i < kRegions - 1; ++i) EXPECT_TRUE(r.intact(ids[i])) << ids[i];
  VaultThrowInfo info;
  ASSERT_TRUE(rebooted.info(200, &info));
  printf("session vault: %u regions of %u B; one 4.5 s throw stored in %u B\n", kRegions, kRegionBytes, info.stored_bytes);
}

TEST(SessionVault, APowerCutAtEveryFlashStepKeepsEveryEarlierThrowAndNeverHalfReadsTheNewOne) {
  // 21 throws held; the 22nd is written (and then the oldest forgotten) with the power cut at
  // each step in turn. After every cut, a reboot must find the 21 whole, and the 22nd either
  // whole or absent.
  NorFlash base(kRegions, kRegionBytes);
  SessionVault v0(base, kRegions);
  v0.mount();
  Kept k0{v0};
  for (uint16_t id = 1; id <= kRegions - 1; ++id) ASSERT_EQ(k0.put(id), VaultPut::Ok);
  const long before = base.steps;
  NorFlash probe = base;
  SessionVault vp(probe, kRegions);
  vp.mount();
  Kept kp{vp};
  ASSERT_EQ(kp.put(500), VaultPut::Ok);
  ASSERT_TRUE(vp.remove(1));
  const long steps = probe.steps - before;
  ASSERT_GT(steps, 3) << "an erase, the body blocks, the head, the forget";
  int cuts = 0;
  for (long cut = 0; cut < steps; ++cut) {
    NorFlash flash = base;
    flash.cut_at = flash.steps + cut;
    SessionVault v(flash, kRegions);
    v.mount();
    Kept k{v};
    const VaultPut put = k.put(500);
    if (put == VaultPut::Ok) v.remove(1);
    NorFlash after = flash;  // power back: the same bits, no cut
    after.cut_at = -1;
    SessionVault rebooted(after, kRegions);
    const uint8_t held = rebooted.mount();
    Kept r{rebooted};
    for (uint16_t id = 2; id <= kRegions - 1; ++id) ASSERT_TRUE(r.intact(id)) << "throw " << id << ", cut at step " << cut;
    VaultThrowInfo info;
    const bool has_new = rebooted.info(500, &info);
    if (has_new) {
      EXPECT_TRUE(r.intact(500)) << "the new throw is whole when it is there (cut " << cut << ")";
    }
    EXPECT_TRUE(rebooted.info(1, &info) || has_new) << "the oldest goes only after the new one is kept (cut " << cut << ")";
    EXPECT_GE(held, kRegions - 2 + 1) << "cut " << cut;
    EXPECT_GE(held, 20u);
    ++cuts;
  }
  printf("power cut at each of %d flash steps of one put + forget: every earlier throw survived\n", cuts);
}

TEST(SessionVault, APutOnARegionErasedAheadOnlyProgramsEvenOnceTheNewestIsAcknowledged) {
  NorFlash flash(4, kRegionBytes);  // reads 0x00: nothing erased yet
  SessionVault vault(flash, 4);
  EXPECT_EQ(vault.mount(), 0u);
  Kept k{vault};
  ASSERT_TRUE(vault.eraseAheadDue()) << "after mount";
  ASSERT_TRUE(vault.eraseAhead());
  EXPECT_FALSE(vault.eraseAheadDue());
  EXPECT_EQ(flash.erases[0], 1);
  ASSERT_EQ(k.put(1), VaultPut::Ok);
  EXPECT_EQ(flash.erases[0], 1) << "region 0 read blank: the put programs only";
  ASSERT_TRUE(vault.eraseAheadDue()) << "after a put";
  ASSERT_TRUE(vault.eraseAhead());
  EXPECT_EQ(flash.erases[1], 1);
  ASSERT_TRUE(vault.eraseAhead()) << "nothing due: a no-op";
  EXPECT_EQ(flash.erases[1] + flash.erases[2] + flash.erases[3], 1);
  // The phone acknowledges the newest (and only) throw at once, as a live session does: the next
  // put still takes the region erased ahead, not the first free one after the newest held.
  ASSERT_TRUE(vault.remove(1));
  EXPECT_FALSE(vault.eraseAheadDue()) << "an ACK may come mid-throw: it asks for no erase";
  ASSERT_EQ(k.put(2), VaultPut::Ok);
  EXPECT_EQ(flash.erases[0], 1);
  EXPECT_EQ(flash.erases[1], 1) << "put 2 went to region 1, erased ahead, and erased nothing";
  // No erase ahead before a put: the region (0x00 here) is erased by the put itself.
  ASSERT_EQ(k.put(3), VaultPut::Ok);
  EXPECT_EQ(flash.erases[2], 1);
  SessionVault rebooted(flash, 4);
  ASSERT_EQ(rebooted.mount(), 2u);
  Kept r{rebooted};
  EXPECT_TRUE(r.intact(2));
  EXPECT_TRUE(r.intact(3));
  // After a reboot the next put goes after the newest (3, region 2): region 3.
  ASSERT_TRUE(rebooted.eraseAheadDue());
  ASSERT_TRUE(rebooted.eraseAhead());
  EXPECT_EQ(flash.erases[3], 1);
  ASSERT_EQ(r.put(4), VaultPut::Ok);
  EXPECT_EQ(flash.erases[3], 1);
  EXPECT_TRUE(r.intact(4));
  // Every region used once: the wear is still round robin.
  for (int e : {flash.erases[0], flash.erases[1], flash.erases[2], flash.erases[3]}) EXPECT_EQ(e, 1);
}

TEST(SessionVault, APowerCutAtEveryStepOfAnEraseAheadAndTheNextPutKeepsEveryThrowAndLeavesAUsableRegion) {
  // 20 throws held, 2 regions free: erase ahead, put, erase ahead, forget the oldest, with the
  // power cut before each step in turn. After every cut a reboot finds the 20 whole, the new one
  // whole or absent, and a put after the reboot works wherever the cut left the free regions.
  NorFlash base(kRegions, kRegionBytes);
  SessionVault v0(base, kRegions);
  v0.mount();
  Kept k0{v0};
  for (uint16_t id = 1; id <= kRegions - 2; ++id) ASSERT_EQ(k0.put(id), VaultPut::Ok);
  const long before = base.steps;
  long steps = 0;
  {
    NorFlash probe = base;
    SessionVault vp(probe, kRegions);
    vp.mount();
    Kept kp{vp};
    ASSERT_TRUE(vp.eraseAhead());
    ASSERT_EQ(kp.put(500), VaultPut::Ok);
    ASSERT_TRUE(vp.eraseAhead());
    ASSERT_TRUE(vp.remove(1));
    steps = probe.steps - before;
  }
  ASSERT_GT(steps, 4) << "an erase ahead, the body blocks and the head, an erase ahead, the forget";
  for (long cut = 0; cut <= steps; ++cut) {
    NorFlash flash = base;
    flash.cut_at = flash.steps + cut;
    SessionVault v(flash, kRegions);
    v.mount();
    Kept k{v};
    v.eraseAhead();
    if (k.put(500) == VaultPut::Ok) {
      v.eraseAhead();
      v.remove(1);
    }
    NorFlash after = flash;
    after.cut_at = -1;
    SessionVault rebooted(after, kRegions);
    const uint8_t held = rebooted.mount();
    Kept r{rebooted};
    for (uint16_t id = 2; id <= kRegions - 2; ++id) ASSERT_TRUE(r.intact(id)) << "throw " << id << ", cut at step " << cut;
    VaultThrowInfo info;
    const bool has_new = rebooted.info(500, &info);
    if (has_new) {
      EXPECT_TRUE(r.intact(500)) << "cut " << cut;
    }
    EXPECT_TRUE(rebooted.info(1, &info) || has_new) << "cut " << cut;
    EXPECT_GE(held, 20u) << "cut " << cut;
    // A half-erased or half-programmed free region is erased by the next put.
    ASSERT_EQ(r.put(600), VaultPut::Ok) << "cut " << cut;
    SessionVault again(after, kRegions);
    again.mount();
    Kept a{again};
    EXPECT_TRUE(a.intact(600)) << "cut " << cut;
    if (has_new) {
      EXPECT_TRUE(a.intact(500)) << "cut " << cut;
    }
  }
  printf("power cut at each of %ld flash steps of erase ahead + put + erase ahead + forget: every throw survived\n", steps + 1);
}

TEST(SessionVault, GarbageAndAHalfErasedRegionAreNotThrows) {
  NorFlash flash(4, kRegionBytes);
  for (auto& r : flash.mem) {
    for (size_t i = 0; i < r.size(); ++i) r[i] = static_cast<uint8_t>(i * 37 + 11);
  }
  SessionVault vault(flash, 4);
  EXPECT_EQ(vault.mount(), 0u);
  Kept k{vault};
  ASSERT_EQ(k.put(7), VaultPut::Ok);
  flash.mem[0][kVaultBlockBytes + 300] ^= 0x10;  // one bit of the body flips
  SessionVault again(flash, 4);
  EXPECT_EQ(again.mount(), 0u) << "a body that fails its CRC is not a throw";
}

}  // namespace
}  // namespace core
}  // namespace moladis

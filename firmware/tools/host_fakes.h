// Host-only fakes of the core's ports (IMU, clock, BLE, display, motor), shared by the device
// simulator and the tests. They record what the core did so it can be checked.
#pragma once

#include <stddef.h>
#include <stdint.h>

#include <string.h>

#include <algorithm>
#include <deque>
#include <vector>

#include "moladis/core/capture_vault.h"
#include "moladis/core/ports.h"
#include "moladis/core/sensor.h"
#include "moladis/core/highg.h"

namespace moladis {
namespace fakes {

class FakeClock final : public core::Clock {
 public:
  uint32_t nowMs() const override { return now_ms; }
  uint32_t now_ms = 1000;
};

// Replays readings; a reading becomes available once the clock reaches its time stamp
// (offset by `start_us`, the uptime at which the replay starts).
class FakeImu final : public core::Imu {
 public:
  FakeImu(const core::SensorConfig& sensor, const FakeClock& clock) : sensor_(sensor), clock_(clock) {}

  bool read(core::ImuReading* out) override {
    if (queue.empty()) return false;
    const uint64_t now_us = static_cast<uint64_t>(clock_.now_ms) * 1000u;
    if (static_cast<uint64_t>(queue.front().timestamp_us) > now_us) return false;
    *out = queue.front();
    queue.pop_front();
    ++delivered;
    return true;
  }
  const core::SensorConfig& config() const override { return sensor_; }

  // Queues `readings` with their time stamps shifted to start at `start_us`.
  void replay(const std::vector<core::ImuReading>& readings, uint32_t start_us) {
    for (core::ImuReading r : readings) {
      r.timestamp_us += start_us;
      queue.push_back(r);
    }
  }

  std::deque<core::ImuReading> queue;
  uint32_t delivered = 0;

 private:
  const core::SensorConfig& sensor_;
  const FakeClock& clock_;
};

// The high-g add-on: samples delivered once the clock reaches their time, like a FIFO drained.
class FakeHighG final : public core::HighGAccel {
 public:
  FakeHighG(const core::HighGConfig& config, const FakeClock& clock) : config_(config), clock_(clock) {}

  bool read(core::HighGReading* out) override {
    if (queue.empty()) return false;
    const uint64_t now_us = static_cast<uint64_t>(clock_.now_ms) * 1000u;
    if (static_cast<uint64_t>(queue.front().timestamp_us) > now_us) return false;
    *out = queue.front();
    queue.pop_front();
    return true;
  }
  const core::HighGConfig& config() const override { return config_; }

  // The IMU's accelerometer as the add-on would see it (same axes), unclipped, at its own rate:
  // `true_g(t_s, axis)` in g, counts of its scale, from `start_us` for `seconds`.
  template <typename F>
  void replay(F true_g, uint32_t start_us, double seconds) {
    const double period_us = 1e9 / config_.odr_mhz;
    const double g_per_count = config_.scale_ng * 1e-9;
    for (uint32_t i = 0; i * period_us < seconds * 1e6; ++i) {
      core::HighGReading r = {};
      r.timestamp_us = start_us + static_cast<uint32_t>(i * period_us + 0.5);
      for (int k = 0; k < 3; ++k) {
        double c = true_g(i * period_us * 1e-6, k) / g_per_count;
        c = c > 32767 ? 32767 : (c < -32768 ? -32768 : c);
        r.accel[k] = static_cast<int16_t>(c < 0 ? c - 0.5 : c + 0.5);
      }
      queue.push_back(r);
    }
  }

  std::deque<core::HighGReading> queue;

 private:
  const core::HighGConfig& config_;
  const FakeClock& clock_;
};

class FakeBle final : public core::BleLink {
 public:
  bool connected() const override { return is_connected; }
  uint16_t mtu() const override { return mtu_value; }
  bool notifyData(const uint8_t* value, size_t len) override {
    if (!is_connected) return false;
    if (refuse_next > 0) {
      --refuse_next;
      return false;
    }
    // ArduinoBLE would truncate silently; the fake records what would have gone on air.
    const size_t on_air = len > static_cast<size_t>(mtu_value - 3) ? mtu_value - 3 : len;
    if (on_air != len) ++truncated;
    notifications.emplace_back(value, value + on_air);
    return true;
  }
  void publishStatus(const uint8_t* value, size_t len) override {
    status.assign(value, value + len);
    ++status_updates;
    if (keep_statuses) {
      statuses.emplace_back(value, value + len);
      throws_at_status.push_back(throws.size());
    }
  }
  void publishThrow(const uint8_t* value, size_t len) override { throws.emplace_back(value, value + len); }

  bool is_connected = false;
  uint16_t mtu_value = 23;
  uint32_t refuse_next = 0;  // the next N notifications find the stack full
  uint32_t truncated = 0;
  std::vector<std::vector<uint8_t>> notifications;
  std::vector<uint8_t> status;
  uint32_t status_updates = 0;
  // With keep_statuses: every status value, and how many throw summaries had gone out before it
  // (what came first on the phone).
  bool keep_statuses = false;
  std::vector<std::vector<uint8_t>> statuses;
  std::vector<size_t> throws_at_status;
  std::vector<std::vector<uint8_t>> throws;  // throw summaries published, in order
};

class FakeDisplay final : public core::Display {
 public:
  void show(const core::ScreenInfo& info) override { shown.push_back(info); }
  std::vector<core::ScreenInfo> shown;
};

class FakeMotor final : public core::Motor {
 public:
  void set(bool on) override {
    if (on != is_on) edges.push_back(on);
    is_on = on;
  }
  bool is_on = false;
  std::vector<bool> edges;
};

// NOR flash in equal regions (the session vault's internal flash): erase sets 0xFF, program
// can only clear bits. Every erase and every program is one step; with `cut_at` >= 0 the
// power is lost before that step: it and every later one fail and change nothing, as after a
// reset nothing more is written (what was written before stays).
class NorFlash final : public core::CaptureVault {
 public:
  NorFlash(uint8_t regions, uint32_t region_bytes)
      : mem(regions, std::vector<uint8_t>(region_bytes, 0x00)), bytes_(region_bytes) {}
  uint32_t regionBytes() const override { return bytes_; }
  bool erase(uint8_t r) override {
    if (!step() || r >= mem.size()) return false;
    std::fill(mem[r].begin(), mem[r].end(), 0xFF);
    ++erases;
    return true;
  }
  bool program(uint8_t r, uint32_t off, const uint8_t* data, uint32_t len) override {
    if (!step() || r >= mem.size() || off + len > bytes_ || off % core::kVaultBlockBytes != 0) return false;
    for (uint32_t i = 0; i < len; ++i) mem[r][off + i] &= data[i];
    ++programs;
    return true;
  }
  bool read(uint8_t r, uint32_t off, uint8_t* out, uint32_t len) override {
    if (r >= mem.size() || off + len > bytes_) return false;
    memcpy(out, mem[r].data() + off, len);
    return true;
  }
  // The power comes back: steps work again (cut_at cleared).
  void powerOn() { cut_at = -1; }

  std::vector<std::vector<uint8_t>> mem;
  long steps = 0;
  long cut_at = -1;
  int erases = 0;
  int programs = 0;

 private:
  bool step() {
    const long now = steps++;
    return !(cut_at >= 0 && now >= cut_at);
  }
  uint32_t bytes_;
};

}  // namespace fakes
}  // namespace moladis

// The device's state machine (idle -> stabilising -> capturing -> processing -> ready ->
// transferring -> acknowledged), the captures it holds, and its answers to the control
// commands of SPEC 6. Portable: the Arduino layer and the host fakes drive it through
// ports.h, and it allocates nothing after construction.
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "moladis/core/calibration.h"
#include "moladis/core/capture_signer.h"
#include "moladis/core/capture_store.h"
#include "moladis/core/capture_vault.h"
#include "moladis/core/continuous.h"
#include "moladis/core/highg.h"
#include "moladis/core/pipeline.h"
#include "moladis/core/ports.h"
#include "moladis/core/session_vault.h"
#include "moladis/core/vibration.h"
#include "moladis/frame_spec/control_command.h"
#include "moladis/frame_spec/session_encoder.h"
#include "moladis/frame_spec/status.h"
#include "moladis/frame_spec/throw_summary.h"

namespace moladis {
namespace core {

// SPEC 7 `state` and `last_result`, as the codec names them.
using frame_spec::CommandResult;
using frame_spec::DeviceState;

constexpr size_t kStatusBytes = frame_spec::kStatusBytes;
constexpr uint16_t kNoPeak = frame_spec::kNoPeakSpeed;
constexpr uint16_t kNoCapture = frame_spec::kNoCapture;

struct DeviceIdentity {
  uint8_t device_id[6];           // BLE address, transmitted byte order
  uint8_t firmware[3];            // major, minor, patch
};

struct DeviceSettings {
  uint32_t stabilise_ms;          // thesis: 20 s for the athlete to settle before the capture
  uint32_t capture_timeout_ms;    // ends a capture whose IMU stopped delivering
  uint8_t notifications_per_poll; // so buttons and status stay responsive during a transfer
  uint32_t busy_screen_ms;        // how long "memory full" stays on the OLED
};

extern const DeviceSettings kDefaultDeviceSettings;

// A speed as status and summaries carry it: cm/s, rounded, 65534 at most, 0 for NaN or negative.
uint16_t speedCmps(float speed_mps);

// What the sketch found at boot, reported in status version 2 (SPEC 7).
struct BootReport {
  ImuKind imu;                    // core::detectImu; None = not identified ("unknown")
  HighGKind highg;                // the add-on in use: None when absent or when its set-up failed
  uint32_t free_heap_bytes;       // after BLE.begin() (mbed_stats_heap_get); 0 = not measured
};

class Device {
 public:
  Device(Imu& imu, BleLink& link, Clock& clock, Display& display, Motor& motor,
         CaptureStore& store, PipelineScratch& scratch, const DeviceIdentity& identity,
         const Calibration& calibration, const DeviceSettings& settings = kDefaultDeviceSettings);

  // Call as often as possible: reads the IMU, advances the phases, sends notifications.
  void poll();

  // Left button (thesis: start) and right button (thesis: start over).
  void pressLeft();
  void pressRight();

  // A write to the `control` characteristic; the result also lands in status.last_result.
  // Re-entrancy: ArduinoBLE's writeValue() spins in poll() while the controller's packets are
  // in flight, and that poll() delivers control writes and connection events. Whatever
  // arrives while the device is inside a BleLink call is queued and applied once that call
  // has returned (between two notifications), so no state changes under a running send;
  // such a queued command returns Ok here and its real result lands in status.last_result.
  CommandResult onControlWrite(const uint8_t* data, size_t len);

  // BLE connection events (queued the same way). A disconnection pauses the transfer (the
  // capture stays held); the app resumes it with RESEND after reconnecting.
  void onConnected();
  void onDisconnected();

  // Non-volatile copies of held captures: each processed capture is written to it, the right
  // ACK clears it, and restoreFromVault() (at boot, before the first poll) holds again what a
  // reset or power loss left there. Without a vault, captures live in RAM only.
  void attachVault(CaptureVault* vault) { vault_ = vault; }
  // The high-g add-on found at boot (highg.h); nullptr (the default) is single-IMU mode, unchanged.
  void attachHighG(HighGAccel* highg) { highg_ = highg; }
  // Returns how many captures came back; capture ids continue after the largest.
  uint8_t restoreFromVault();
  // Vault writes or clears that failed (the capture is still held in RAM), and settings saves
  // that failed (the mode is changed, but a reset would bring back the previous one).
  uint32_t vaultFailures() const { return vault_failures_; }

  void setBatteryPercent(uint8_t percent) { battery_pct_ = percent; }
  // Once at boot, before the first poll; without it the status says unknown / none / 0.
  void setBootReport(const BootReport& report) { boot_ = report; }
  // Capture numbers continue from a stored value after a power cycle (0 and 0xFFFF skipped).
  void setNextCaptureId(uint16_t id) { next_capture_id_ = (id == 0 || id == kNoCapture) ? 1 : id; }
  void setCalibration(const Calibration& calibration) { calibration_ = calibration; }
  // The flash of continuous mode's store (session_vault.h, `regions` regions). The SessionVault
  // itself is built and mounted each time continuous mode starts, in the ring slot's idle
  // trajectory array beside the sampler (no static RAM: arduino/RAM.md). Without this flash,
  // continuous mode cannot keep a throw and set_mode continuous is refused.
  void attachSessionFlash(CaptureVault* flash, uint8_t regions) {
    session_flash_ = flash;
    session_regions_ = regions;
  }
  // The settings record's flash (settings_store.h, kSettingsRegions regions): set_mode's mode is
  // saved there whenever it changes, and restoreMode() brings it back after a reset.
  void attachSettingsFlash(CaptureVault* flash) { settings_flash_ = flash; }
  // At boot, after attachSessionFlash() and before the first poll: the mode the last set_mode
  // saved (button when nothing valid is stored). Returns setMode's result: continuous mode
  // without session flash stays button (BadRange). Saves nothing.
  CommandResult restoreMode();
  // The mounted session vault in continuous mode; nullptr in button mode.
  const SessionVault* sessionVault() const { return session_vault_; }
  // The capture mode (set_mode, SPEC 6), with set_mode's result. Button: the left button and
  // start_capture take a capture, as always. Continuous (device_continuous.cpp): every IMU
  // sample goes into a ring and the detector; each throw found is processed, kept in the session
  // vault and its summary published on `throws`; start_capture is refused (Busy). Refused
  // (Busy) mid-capture and while button captures are held in RAM (their slots become the ring);
  // BadRange without a session vault. Kept across resets (attachSettingsFlash, restoreMode).
  CommandResult setMode(frame_spec::DeviceMode mode);
  frame_spec::DeviceMode mode() const { return mode_; }
  // Continuous mode's sampler (ring, bias, orientation, detector); nullptr in button mode.
  const ContinuousSampler* sampler() const { return sampler_; }
  // Detected windows: kept in the vault, dropped under the detector's speed gate (swings),
  // refused because the vault was full, lost to a flash error or a window too big to store.
  uint32_t throwsKept() const { return throws_kept_; }
  uint32_t windowsGated() const { return windows_gated_; }
  uint32_t throwsRefused() const { return throws_refused_; }
  uint32_t throwsLost() const { return throws_lost_; }

  DeviceState state() const { return state_; }
  CommandResult lastResult() const { return last_result_; }
  uint16_t lastPeakSpeedCmps() const { return last_peak_cmps_; }
  const CaptureStore& store() const { return store_; }
  // The capture being sent, or nullptr.
  const CaptureSlot* transferSlot() const { return transfer_slot_; }
  const frame_spec::SessionEncoder* transferEncoder() const { return encoder_; }
  // The signing key set_secret gave (0 = none; SPEC 13).
  uint32_t signingKeyId() const { return signer_.keyId(); }
  // Notifications sent since start-up (resends included).
  uint32_t notificationsSent() const { return notifications_sent_; }
  // Control writes refused because kMaxQueuedEvents were already waiting (result Busy).
  uint32_t eventsDropped() const { return events_dropped_; }
  // Largest number of events that waited at once, for tests of the re-entrant path.
  uint8_t eventsQueuedMax() const { return events_queued_max_; }

  // The status value of SPEC 7 (version 3, 20 bytes).
  void statusBytes(uint8_t out[kStatusBytes]) const;

 private:
  struct SeqRange {
    uint16_t from;
    uint16_t to;                  // inclusive
  };
  static constexpr size_t kMaxPendingRanges = 16;

  // An event that arrived re-entrantly, from inside a BleLink call.
  enum class EventKind : uint8_t { ControlWrite, Connected, Disconnected };
  struct QueuedEvent {
    EventKind kind;
    uint8_t len;
    uint8_t bytes[frame_spec::kCommandBytesMax];
  };
  // A central writes with response, so it has at most one command in flight per connection;
  // eight covers commands, reconnects and their status reads piling up during one send.
  static constexpr uint8_t kMaxQueuedEvents = 8;

  CommandResult applyControlWrite(const uint8_t* data, size_t len);
  void applyDisconnected();
  bool enqueue(EventKind kind, const uint8_t* data, size_t len);
  // Applies queued events, unless a BleLink call is running or they are being applied.
  void applyQueued();
  // The only two calls into the BleLink that can re-enter the device.
  bool sendNotification(const uint8_t* value, size_t len);
  void sendStatus(const uint8_t* value, size_t len);

  CommandResult startCapture();
  CommandResult startTransfer(uint16_t capture_id);
  CommandResult resend(uint16_t capture_id, uint16_t from_seq, uint16_t to_seq);
  CommandResult ack(uint16_t capture_id, uint32_t crc32);
  CommandResult forget(CaptureSlot* slot);   // ack and delete_throw: frees the slot and its vault copy
  CommandResult listHeld();
  CommandResult switchMode(frame_spec::DeviceMode mode);  // setMode without the settings save
  void sendThrow(const CaptureSlot& slot);
  // The 20-byte summary of a processed capture; `release_s` from its first sample in time.
  void throwSummaryOf(const CaptureSlot& slot, bool detected, float release_s, uint8_t* value) const;
  void publishThrowValue(const uint8_t* value);  // wraps the re-entrant BleLink call
  void acknowledged();            // the vibration and the phase after a throw is forgotten

  // Continuous mode (device_continuous.cpp).
  bool continuous() const { return sampler_ != nullptr; }
  CommandResult enterContinuous();
  void leaveContinuous();
  void pollContinuous(uint32_t now_ms);
  // Out of the ring into work_ (`newest_us`: the time stamp of the reading that cut it), with
  // the add-on's samples of the same span when one is attached.
  void takeWindow(const DetectWindow& w, uint32_t now_ms, uint32_t newest_us);
  bool loadWindow(const DetectWindow& w, uint32_t now_ms, uint32_t newest_us);
  bool candidateWaits() const;
  // The add-on's ring (highg.h) in continuous mode, in the ring slot's lent storage.
  HighGRing* highGRing();
  void processWindow();
  // pipelineRun on work_, end-anchored windows (SPEC 4.7) from the closing still backwards with
  // the results turned forward; their samples are restored from the ring or (from_vault) the
  // vault. False: they could not be restored.
  bool runPipeline(CaptureSlot& slot, bool from_vault);
  // A held throw ready to send in work_ (loaded from the vault if it is not there yet), or nullptr.
  CaptureSlot* heldThrow(uint16_t throw_id);
  bool oldestThrow(uint16_t* throw_id) const;
  CommandResult ackThrow(uint16_t throw_id, uint32_t crc32);
  CommandResult forgetThrow(uint16_t throw_id);
  CommandResult listThrows();
  uint8_t heldCount() const;      // what status and the OLED call captures held
  void abortTransfer();
  bool openEncoder(CaptureSlot* slot, uint8_t chunk_bytes);
  void closeTransfer();
  void closeEncoder();            // destroys the encoder in encoder_storage_, if any

  void pollStabilising(uint32_t now_ms);
  void pollCapturing(uint32_t now_ms);
  void pollProcessing();
  void pollTransfer();
  void drainHighG(CaptureSlot* slot);  // into the slot's window, or discarded when slot is nullptr
  void finishCapture(uint32_t now_ms);
  void settle();                  // Ready when captures are held, else Idle
  void publishIfChanged();
  void updateDisplay(uint32_t now_ms);

  Imu& imu_;
  HighGAccel* highg_ = nullptr;
  uint32_t imu_t0_us_ = 0;        // timestamp of the filling capture's raw sample 0
  BleLink& link_;
  Clock& clock_;
  Display& display_;
  VibrationPlayer vibration_;
  CaptureStore& store_;
  PipelineScratch& scratch_;
  DeviceIdentity identity_;
  Calibration calibration_;
  DeviceSettings settings_;

  DeviceState state_ = DeviceState::Idle;
  frame_spec::DeviceMode mode_ = frame_spec::DeviceMode::Button;
  CommandResult last_result_ = CommandResult::Ok;
  uint8_t battery_pct_ = 255;
  BootReport boot_ = {ImuKind::None, HighGKind::None, 0};
  uint16_t last_peak_cmps_ = kNoPeak;
  uint16_t next_capture_id_ = 1;
  bool time_known_ = false;
  uint64_t unix_ms_at_uptime_zero_ = 0;

  uint32_t phase_start_ms_ = 0;
  bool start_vibrated_ = false;
  CaptureSlot* filling_ = nullptr;
  uint32_t last_timestamp_us_ = 0;
  uint32_t busy_until_ms_ = 0;
  bool showing_busy_ = false;

  CaptureSigner signer_;           // issue 24 row 11: set_secret's key, each capture's Signature
  CaptureVault* vault_ = nullptr;
  uint32_t vault_failures_ = 0;

  CaptureVault* settings_flash_ = nullptr;
  CaptureVault* session_flash_ = nullptr;
  uint8_t session_regions_ = 0;
  SessionVault* session_vault_ = nullptr;  // continuous mode only, in the ring slot's storage
  // In continuous mode both RAM slots are the device's: ring_slot_ lends its sample array (and
  // the rest of its trajectory array, where sampler_ itself is constructed) to the ring; work_
  // holds a detected window while it is processed, then one held throw's stream (loaded_id_).
  ContinuousSampler* sampler_ = nullptr;
  CaptureSlot* work_ = nullptr;
  CaptureSlot* ring_slot_ = nullptr;
  uint16_t loaded_id_ = kNoCapture;
  bool window_reversed_ = false;
  // The loaded window's core (the turn run that armed the detector), in window samples: the
  // release of a window with no still at either end is read from it (detect.h detectWhipPeak).
  uint32_t window_core_first_ = 0;
  uint32_t window_core_last_ = 0;
  bool storage_error_ = false;
  uint32_t throws_kept_ = 0;
  uint32_t windows_gated_ = 0;
  uint32_t throws_refused_ = 0;
  uint32_t throws_lost_ = 0;

  CaptureSlot* transfer_slot_ = nullptr;
  // The open encoder lives in this storage (placement new; gnu++14 has no std::optional,
  // and the core allocates nothing). encoder_ is null or points into it.
  alignas(frame_spec::SessionEncoder) uint8_t encoder_storage_[sizeof(frame_spec::SessionEncoder)];
  frame_spec::SessionEncoder* encoder_ = nullptr;
  SeqRange pending_[kMaxPendingRanges] = {};
  size_t pending_count_ = 0;
  uint32_t notifications_sent_ = 0;
  uint8_t notification_[frame_spec::kNotificationBytesMax] = {};

  QueuedEvent events_[kMaxQueuedEvents] = {};
  uint8_t event_head_ = 0;        // index of the oldest queued event
  uint8_t event_count_ = 0;
  uint8_t link_depth_ = 0;        // BleLink calls running (nested through status publishes)
  bool applying_ = false;
  uint32_t events_dropped_ = 0;
  uint8_t events_queued_max_ = 0;

  uint8_t published_status_[kStatusBytes] = {};
  bool status_published_ = false;
  ScreenInfo shown_ = {};
  bool screen_shown_ = false;
};

}  // namespace core
}  // namespace moladis

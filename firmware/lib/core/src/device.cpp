#include "moladis/core/device.h"

#include <string.h>

#include <new>

namespace moladis {
namespace core {

using frame_spec::CommandOp;
using frame_spec::ControlCommand;
using frame_spec::FrameResult;
using frame_spec::SessionEncoder;

const DeviceSettings kDefaultDeviceSettings = {
    20000,  // stabilise_ms
    8000,   // capture_timeout_ms: 6 s of samples plus margin
    8,      // notifications_per_poll
    3000,   // busy_screen_ms
};

namespace {

// The vibration ends half a second before the capture so the motor does not shake the
// opening still period the pipeline takes its orientation from.
constexpr uint32_t kStartVibrationLeadMs = 1000;

}  // namespace

uint16_t speedCmps(float speed_mps) {
  const float cmps = speed_mps * 100.0f + 0.5f;
  if (!(cmps >= 0.0f)) return 0;
  if (cmps >= 65534.0f) return 65534;
  return static_cast<uint16_t>(cmps);
}

Device::Device(Imu& imu, BleLink& link, Clock& clock, Display& display, Motor& motor,
               CaptureStore& store, PipelineScratch& scratch, const DeviceIdentity& identity,
               const Calibration& calibration, const DeviceSettings& settings)
    : imu_(imu),
      link_(link),
      clock_(clock),
      display_(display),
      vibration_(motor),
      store_(store),
      scratch_(scratch),
      identity_(identity),
      calibration_(calibration),
      settings_(settings) {}

// ---------------------------------------------------------------------------------------
// Phases

void Device::poll() {
  const uint32_t now_ms = clock_.nowMs();
  vibration_.poll(now_ms);
  if (continuous()) {
    pollContinuous(now_ms);
  } else switch (state_) {
    case DeviceState::Stabilising: pollStabilising(now_ms); break;
    case DeviceState::Capturing: pollCapturing(now_ms); break;
    case DeviceState::Processing: pollProcessing(); break;
    case DeviceState::Transferring: pollTransfer(); break;
    default: {
      // Keep the IMU's FIFO from overflowing while nobody needs its samples.
      ImuReading discard;
      for (int i = 0; i < 32 && imu_.read(&discard); ++i) {
      }
      drainHighG(nullptr);
      break;
    }
  }
  publishIfChanged();
  applyQueued();
  updateDisplay(clock_.nowMs());
}

void Device::pollStabilising(uint32_t now_ms) {
  ImuReading discard;
  while (imu_.read(&discard)) {
  }
  drainHighG(nullptr);
  const uint32_t elapsed = now_ms - phase_start_ms_;
  const uint32_t lead = settings_.stabilise_ms > kStartVibrationLeadMs ? kStartVibrationLeadMs : 0;
  if (!start_vibrated_ && elapsed + lead >= settings_.stabilise_ms) {
    vibration_.play(Vibration::CaptureStarting, now_ms);
    start_vibrated_ = true;
  }
  if (elapsed >= settings_.stabilise_ms) {
    state_ = DeviceState::Capturing;
    phase_start_ms_ = now_ms;
  }
}

void Device::pollCapturing(uint32_t now_ms) {
  CaptureSlot& slot = *filling_;
  ImuReading r;
  while (slot.sample_count < kCaptureSamples && imu_.read(&r)) {
    PackedSample& s = slot.raw[slot.sample_count];
    if (slot.sample_count == 0) {
      s.dt_us = 0;
      imu_t0_us_ = r.timestamp_us;
      slot.header.start_uptime_ms = now_ms;
      slot.header.start_unix_ms = time_known_ ? unix_ms_at_uptime_zero_ + now_ms : 0;
    } else {
      const uint32_t dt = r.timestamp_us - last_timestamp_us_;
      if (dt > 0xFFFFu) ++slot.long_gaps;
      s.dt_us = static_cast<uint16_t>(dt > 0xFFFFu ? 0xFFFFu : dt);
    }
    last_timestamp_us_ = r.timestamp_us;
    for (int i = 0; i < 3; ++i) {
      s.accel[i] = r.accel[i];
      s.gyro[i] = r.gyro[i];
      s.mag[i] = imu_.config().has_mag ? r.mag[i] : 0;
    }
    if (highg_ != nullptr) {
      const int16_t clip = imu_.config().accel_clip_counts;
      for (int i = 0; i < 3; ++i) {
        if (r.accel[i] >= clip || r.accel[i] <= -clip) {
          slot.highg.noteImuClip(r.timestamp_us);
          break;
        }
      }
    }
    ++slot.sample_count;
  }
  // Same loop, after the IMU: its FIFO holds what came in meanwhile, each sample with its time.
  drainHighG(slot.sample_count > 0 ? &slot : nullptr);
  if (slot.sample_count >= kCaptureSamples ||
      now_ms - phase_start_ms_ >= settings_.capture_timeout_ms) {
    finishCapture(now_ms);
  }
}

void Device::drainHighG(CaptureSlot* slot) {
  if (highg_ == nullptr) return;
  HighGReading r;
  // Bounded: 64 samples is 80 ms at 800 Hz, more than one loop pass ever waits.
  for (int i = 0; i < 64 && highg_->read(&r); ++i) {
    if (slot != nullptr) slot->highg.push(r, imu_t0_us_);
  }
}

void Device::finishCapture(uint32_t now_ms) {
  if (filling_->sample_count == 0) {
    // The IMU delivered nothing: nothing to keep or send.
    store_.release(filling_);
    filling_ = nullptr;
    state_ = DeviceState::Error;
    vibration_.play(Vibration::Refused, now_ms);
    return;
  }
  vibration_.play(Vibration::CaptureDone, now_ms);
  // Processing runs on the next poll, so the status notify and the OLED say so first.
  state_ = DeviceState::Processing;
}

void Device::pollProcessing() {
  CaptureSlot& slot = *filling_;
  frame_spec::SessionHeader& h = slot.header;
  h.sample_count = slot.sample_count;
  if (highg_ != nullptr && slot.highg.count() > 0) {
    // spec_version 2 only when the add-on delivered samples (SPEC 4.5): without it, v1 as before.
    highGHeaderFill(highg_->config(), slot.highg.count(), &h);
  }
  pipelineRun(slot, scratch_);
  // The CRC is known from now on, so an ACK is checked even when the capture was received in
  // an earlier connection than the one the ACK arrives on.
  const frame_spec::Signature* signature = signer_.sign(store_.indexOf(&slot), &h, slot);  // SPEC 13
  SessionEncoder hasher(h, slot, frame_spec::kChunkBytesMax);
  hasher.setSignature(signature);
  const frame_spec::FrameError error = hasher.begin();
  filling_ = nullptr;
  if (!error.ok()) {
    // Only a step above 65535 us can get here (counts and header are ours); such a capture
    // cannot be encoded, so it is dropped rather than held forever.
    store_.release(&slot);
    state_ = DeviceState::Error;
    return;
  }
  slot.crc32 = hasher.crc32();
  store_.hold(&slot);
  // Blocking (erase + program, ~1.5 s of flash on the nRF52840, still in "Calculando"): once
  // this returns, a reset no longer loses the throw.
  if (vault_ != nullptr && !vaultSave(*vault_, store_.indexOf(&slot), slot)) ++vault_failures_;
  last_peak_cmps_ = speedCmps(slot.summary.peak_speed_mps);
  state_ = DeviceState::Ready;
}

uint8_t Device::restoreFromVault() {
  if (vault_ == nullptr) return 0;
  uint8_t restored = 0;
  CaptureSlot* newest = nullptr;
  for (uint32_t i = 0; i < kCaptureSlots; ++i) {
    CaptureSlot* slot = store_.beginRestore(i);
    if (slot == nullptr) continue;
    if (!vaultLoad(*vault_, static_cast<uint8_t>(i), slot) || !CaptureSigner::unsignRestored(slot)) {
      store_.release(slot);
      continue;
    }
    store_.hold(slot);
    ++restored;
    if (newest == nullptr || static_cast<int16_t>(slot->header.capture_id - newest->header.capture_id) > 0) {
      newest = slot;
    }
  }
  static_assert(kCaptureSlots == 2, "the order fix-up below assumes two slots");
  if (restored == 2) {
    // Send the older capture first, as before the reset (ids are allocated in order).
    CaptureSlot& a = store_.slot(0);
    CaptureSlot& b = store_.slot(1);
    const bool a_newer = &a == newest;
    if (a_newer == (a.order < b.order)) {
      const uint32_t order = a.order;
      a.order = b.order;
      b.order = order;
    }
  }
  if (newest != nullptr) {
    setNextCaptureId(static_cast<uint16_t>(newest->header.capture_id + 1));
    last_peak_cmps_ = speedCmps(newest->summary.peak_speed_mps);
    settle();
  }
  return restored;
}

void Device::settle() {
  state_ = heldCount() > 0 ? DeviceState::Ready : DeviceState::Idle;
}

// ---------------------------------------------------------------------------------------
// Buttons and commands

void Device::pressLeft() {
  last_result_ = startCapture();
  publishIfChanged();
  applyQueued();
}

void Device::pressRight() {
  const uint32_t now_ms = clock_.nowMs();
  showing_busy_ = false;
  if (state_ == DeviceState::Stabilising) {
    // Start over: the athlete was not ready.
    store_.release(filling_);
    filling_ = nullptr;
    settle();
  } else if (state_ == DeviceState::Acknowledged || state_ == DeviceState::Error) {
    settle();
  }
  publishIfChanged();
  applyQueued();
  updateDisplay(now_ms);
}

CommandResult Device::startCapture() {
  const uint32_t now_ms = clock_.nowMs();
  switch (state_) {
    case DeviceState::Stabilising:
    case DeviceState::Capturing:
    case DeviceState::Processing:
    case DeviceState::Transferring:
      return CommandResult::Busy;
    default:
      break;
  }
  if (continuous()) return CommandResult::Busy;  // the detector takes the throws
  CaptureSlot* slot = store_.beginCapture();
  if (slot == nullptr) {
    vibration_.play(Vibration::Refused, now_ms);
    showing_busy_ = true;
    busy_until_ms_ = now_ms + settings_.busy_screen_ms;
    return CommandResult::Busy;
  }
  const SensorConfig& sensor = imu_.config();
  frame_spec::SessionHeader& h = slot->header;
  h = sensorHeader(sensor, calibration_);
  memcpy(h.device_id, identity_.device_id, sizeof h.device_id);
  memcpy(h.firmware, identity_.firmware, sizeof h.firmware);
  h.capture_id = next_capture_id_;
  next_capture_id_ = static_cast<uint16_t>(next_capture_id_ + 1);
  if (next_capture_id_ == kNoCapture) next_capture_id_ = 1;  // 0xFFFF means "oldest"
  filling_ = slot;
  showing_busy_ = false;
  start_vibrated_ = false;
  phase_start_ms_ = now_ms;
  state_ = DeviceState::Stabilising;
  if (settings_.stabilise_ms == 0) pollStabilising(now_ms);
  return CommandResult::Ok;
}

CommandResult Device::onControlWrite(const uint8_t* data, size_t len) {
  if (link_depth_ > 0) {
    // Inside writeValue()'s poll(): applied after the send, between notifications.
    if (!enqueue(EventKind::ControlWrite, data, len)) {
      last_result_ = CommandResult::Busy;
      return CommandResult::Busy;
    }
    return CommandResult::Ok;
  }
  const CommandResult result = applyControlWrite(data, len);
  applyQueued();
  return result;
}

CommandResult Device::applyControlWrite(const uint8_t* data, size_t len) {
  ControlCommand command;
  const frame_spec::FrameError error = frame_spec::commandDecode(data, len, &command);
  CommandResult result = CommandResult::Ok;
  if (!error.ok()) {
    result = error.result == FrameResult::UnknownCommand ? CommandResult::UnknownCommand
                                                          : CommandResult::BadLength;
  } else {
    switch (command.op) {
      case CommandOp::StartCapture: result = startCapture(); break;
      case CommandOp::StartTransfer: result = startTransfer(command.capture_id); break;
      case CommandOp::Resend:
        result = resend(command.capture_id, command.from_seq, command.to_seq);
        break;
      case CommandOp::Ack: result = ack(command.capture_id, command.crc32); break;
      case CommandOp::SetTime:
        unix_ms_at_uptime_zero_ = command.unix_ms - clock_.nowMs();
        time_known_ = true;
        break;
      case CommandOp::Abort: abortTransfer(); break;
      case CommandOp::SetSecret: signer_.setKey(command.key_id, command.secret); break;  // SPEC 13.1
      case CommandOp::SetMode:
        result = command.mode >= frame_spec::spec::kModesCount
                     ? CommandResult::BadRange
                     : setMode(static_cast<frame_spec::DeviceMode>(command.mode));
        break;
      case CommandOp::DeleteThrow: {
        if (continuous()) {
          result = forgetThrow(command.throw_id);
          break;
        }
        CaptureSlot* slot = store_.findHeld(command.throw_id);
        result = slot == nullptr ? CommandResult::NoSuchCapture : forget(slot);
        break;
      }
      case CommandOp::ListHeld: result = listHeld(); break;
    }
  }
  last_result_ = result;
  publishIfChanged();
  return result;
}

bool Device::openEncoder(CaptureSlot* slot, uint8_t chunk_bytes) {
  if (transfer_slot_ == slot && encoder_ && encoder_->chunkBytes() == chunk_bytes) return true;
  closeEncoder();
  encoder_ = new (encoder_storage_) SessionEncoder(slot->header, *slot, chunk_bytes);
  encoder_->setSignature(signer_.signatureFor(store_.indexOf(slot), slot->header));
  if (!encoder_->begin().ok()) {
    // The running transfer's encoder is gone with it: nothing pending may outlive it.
    closeTransfer();
    if (state_ == DeviceState::Transferring) settle();
    return false;
  }
  transfer_slot_ = slot;
  return true;
}

CommandResult Device::startTransfer(uint16_t capture_id) {
  if (state_ == DeviceState::Stabilising || state_ == DeviceState::Capturing ||
      state_ == DeviceState::Processing || candidateWaits()) {
    return CommandResult::Busy;  // candidateWaits: the work slot holds a window (takeWindow)
  }
  CaptureSlot* slot = nullptr;
  if (continuous()) {
    uint16_t id = capture_id;
    if (capture_id == frame_spec::kOldestCapture && !oldestThrow(&id)) return CommandResult::NoSuchCapture;
    slot = heldThrow(id);
  } else {
    slot = capture_id == frame_spec::kOldestCapture ? store_.oldestHeld() : store_.findHeld(capture_id);
  }
  if (slot == nullptr) return CommandResult::NoSuchCapture;
  // A new transfer fixes chunk_bytes from this connection's MTU (SPEC 3).
  const uint8_t chunk = frame_spec::chunkBytesForMtu(link_.mtu());
  if (!openEncoder(slot, chunk)) return CommandResult::NoSuchCapture;
  slot->transfer_chunk_bytes = chunk;
  pending_count_ = 0;
  pending_[pending_count_++] =
      SeqRange{0, static_cast<uint16_t>(encoder_->notificationCount() - 1)};
  state_ = DeviceState::Transferring;
  return CommandResult::Ok;
}

CommandResult Device::resend(uint16_t capture_id, uint16_t from_seq, uint16_t to_seq) {
  if (state_ == DeviceState::Stabilising || state_ == DeviceState::Capturing ||
      state_ == DeviceState::Processing || candidateWaits()) {
    return CommandResult::Busy;
  }
  if (continuous() && pending_count_ > 0 && loaded_id_ != capture_id && session_vault_->holds(capture_id)) {
    return CommandResult::Busy;  // checked before heldThrow() would load it over the running one
  }
  CaptureSlot* slot = continuous() ? heldThrow(capture_id) : store_.findHeld(capture_id);
  if (slot == nullptr) return CommandResult::NoSuchCapture;
  // One capture is sent at a time: the pending ranges belong to the current one.
  if (pending_count_ > 0 && slot != transfer_slot_) return CommandResult::Busy;
  // A resend continues a transfer that was started; there is no chunk size to resend with
  // before that.
  if (slot->transfer_chunk_bytes == 0) return CommandResult::BadRange;
  if (frame_spec::chunkBytesForMtu(link_.mtu()) < slot->transfer_chunk_bytes) {
    // ArduinoBLE would truncate every notification: the app must start the transfer again.
    return CommandResult::MtuChanged;
  }
  if (!openEncoder(slot, slot->transfer_chunk_bytes)) return CommandResult::NoSuchCapture;
  const uint32_t last = encoder_->notificationCount() - 1;
  const uint32_t to = to_seq == frame_spec::kLastSeq ? last : to_seq;
  if (from_seq > to || to > last) return CommandResult::BadRange;
  if (pending_count_ == kMaxPendingRanges) return CommandResult::Busy;
  // Resends go before the rest of the transfer: they fill holes the app is waiting on.
  for (size_t i = pending_count_; i > 0; --i) pending_[i] = pending_[i - 1];
  pending_[0] = SeqRange{from_seq, static_cast<uint16_t>(to)};
  ++pending_count_;
  state_ = DeviceState::Transferring;
  return CommandResult::Ok;
}

CommandResult Device::ack(uint16_t capture_id, uint32_t crc32) {
  if (continuous()) return ackThrow(capture_id, crc32);
  CaptureSlot* slot = store_.findHeld(capture_id);
  if (slot == nullptr) return CommandResult::NoSuchCapture;
  if (slot->crc32 != crc32) return CommandResult::CrcMismatch;
  return forget(slot);
}

CommandResult Device::forget(CaptureSlot* slot) {
  if (transfer_slot_ == slot) closeTransfer();
  if (vault_ != nullptr && !vaultForget(*vault_, store_.indexOf(slot))) ++vault_failures_;
  store_.release(slot);
  acknowledged();
  return CommandResult::Ok;
}

void Device::acknowledged() {
  vibration_.play(Vibration::Acknowledged, clock_.nowMs());
  // A transfer of another capture keeps going; a capture in progress keeps its phase.
  const bool other_transfer = state_ == DeviceState::Transferring && pending_count_ > 0;
  if (!other_transfer && (state_ == DeviceState::Ready || state_ == DeviceState::Transferring ||
                          state_ == DeviceState::Idle || state_ == DeviceState::Acknowledged)) {
    state_ = DeviceState::Acknowledged;
  }
}

CommandResult Device::listHeld() {
  if (continuous()) return listThrows();
  // Oldest first (SPEC 6): by the slots' order, at most kCaptureSlots of them.
  uint32_t after = 0;
  for (uint32_t n = 0; n < kCaptureSlots; ++n) {
    const CaptureSlot* next = nullptr;
    for (uint32_t i = 0; i < kCaptureSlots; ++i) {
      const CaptureSlot& s = store_.slot(i);
      if (s.state == SlotState::Held && s.order > after && (next == nullptr || s.order < next->order)) next = &s;
    }
    if (next == nullptr) break;
    after = next->order;
    sendThrow(*next);
  }
  return CommandResult::Ok;
}

void Device::sendThrow(const CaptureSlot& slot) {
  uint8_t value[frame_spec::kThrowSummaryBytes];
  throwSummaryOf(slot, false, slot.summary.peak_time_s, value);  // button / start_capture captures
  publishThrowValue(value);
}

void Device::throwSummaryOf(const CaptureSlot& slot, bool detected, float release_s, uint8_t* value) const {
  frame_spec::ThrowSummary t = {};
  t.summary_version = frame_spec::spec::kSummaryVersion;
  t.detected = detected;
  t.throw_id = slot.header.capture_id;
  const float release_ms = release_s > 0.0f ? release_s * 1000.0f : 0.0f;
  t.release_unix_ms = slot.header.start_unix_ms == 0
                          ? 0
                          : slot.header.start_unix_ms + static_cast<uint64_t>(release_ms);
  t.peak_speed_cmps = speedCmps(slot.summary.peak_speed_mps);
  const bool interval = slot.summary.peak_speed_high_mps > 0.0f;
  t.peak_speed_low_cmps = interval ? speedCmps(slot.summary.peak_speed_low_mps) : frame_spec::kNoSpeed;
  t.peak_speed_high_cmps = interval ? speedCmps(slot.summary.peak_speed_high_mps) : frame_spec::kNoSpeed;
  t.sample_count = static_cast<uint16_t>(slot.sample_count > 0xFFFFu ? 0xFFFFu : slot.sample_count);
  static_assert(frame_spec::kThrowSummaryBytes == kThrowSummaryValueBytes, "SPEC 7.1: 20 bytes");
  if (frame_spec::throwSummaryEncode(t, value) == 0) memset(value, 0, frame_spec::kThrowSummaryBytes);
}

void Device::publishThrowValue(const uint8_t* value) {
  // Like every BleLink call: what arrives re-entrantly meanwhile is queued (device.h).
  ++link_depth_;
  link_.publishThrow(value, frame_spec::kThrowSummaryBytes);
  --link_depth_;
}

void Device::abortTransfer() {
  pending_count_ = 0;
  if (state_ == DeviceState::Transferring) settle();
}

void Device::closeTransfer() {
  pending_count_ = 0;
  closeEncoder();
  transfer_slot_ = nullptr;
}

void Device::closeEncoder() {
  if (encoder_ != nullptr) encoder_->~SessionEncoder();
  encoder_ = nullptr;
}

void Device::onConnected() {
  if (link_depth_ > 0) {
    enqueue(EventKind::Connected, nullptr, 0);  // full: the next publish covers it anyway
    return;
  }
  publishIfChanged();
  applyQueued();
}

void Device::onDisconnected() {
  if (link_depth_ > 0) {
    if (!enqueue(EventKind::Disconnected, nullptr, 0)) {
      // Every queued command came from a connection that is gone now, or an older one.
      event_count_ = 0;
      enqueue(EventKind::Disconnected, nullptr, 0);
    }
    return;
  }
  applyDisconnected();
  applyQueued();
}

void Device::applyDisconnected() {
  // The capture stays held and keeps its chunk size; RESEND resumes it (SPEC 6).
  pending_count_ = 0;
  if (state_ == DeviceState::Transferring) settle();
  status_published_ = false;
}

bool Device::enqueue(EventKind kind, const uint8_t* data, size_t len) {
  if (event_count_ >= kMaxQueuedEvents) {
    ++events_dropped_;
    return false;
  }
  QueuedEvent& e = events_[(event_head_ + event_count_) % kMaxQueuedEvents];
  e.kind = kind;
  // A longer write is a bad command anyway: keep one byte too many so it stays BadLength.
  const size_t kept = len > sizeof e.bytes ? sizeof e.bytes : len;
  e.len = static_cast<uint8_t>(len > sizeof e.bytes ? sizeof e.bytes + 1 : len);
  if (kept > 0) memcpy(e.bytes, data, kept);
  ++event_count_;
  if (event_count_ > events_queued_max_) events_queued_max_ = event_count_;
  return true;
}

void Device::applyQueued() {
  if (link_depth_ > 0 || applying_) return;
  applying_ = true;
  while (event_count_ > 0) {
    // Copied out first: applying it can publish status, which can queue more events.
    const QueuedEvent e = events_[event_head_];
    event_head_ = static_cast<uint8_t>((event_head_ + 1) % kMaxQueuedEvents);
    --event_count_;
    switch (e.kind) {
      case EventKind::ControlWrite: {
        // An over-long write was kept as kCommandBytesMax + 1 bytes: decode a padded copy.
        uint8_t padded[sizeof e.bytes + 1] = {};
        const size_t kept = e.len > sizeof e.bytes ? sizeof e.bytes : e.len;
        memcpy(padded, e.bytes, kept);
        applyControlWrite(padded, e.len);
        break;
      }
      case EventKind::Connected: publishIfChanged(); break;
      case EventKind::Disconnected: applyDisconnected(); break;
    }
  }
  applying_ = false;
}

bool Device::sendNotification(const uint8_t* value, size_t len) {
  ++link_depth_;
  const bool accepted = link_.notifyData(value, len);
  --link_depth_;
  return accepted;
}

void Device::sendStatus(const uint8_t* value, size_t len) {
  ++link_depth_;
  link_.publishStatus(value, len);
  --link_depth_;
}

// ---------------------------------------------------------------------------------------
// Transfer

void Device::pollTransfer() {
  if (!link_.connected()) {
    applyDisconnected();
    return;
  }
  for (uint8_t sent = 0; sent < settings_.notifications_per_poll; ++sent) {
    // Re-checked every time: the events applied after the previous send may have ended,
    // redirected or paused the transfer, or changed the MTU.
    if (state_ != DeviceState::Transferring || pending_count_ == 0 || encoder_ == nullptr) break;
    const uint16_t seq = pending_[0].from;
    const size_t max_value = static_cast<size_t>(link_.mtu() < 23 ? 23 : link_.mtu()) - 3;
    const size_t len = encoder_->notification(seq, notification_, sizeof notification_);
    if (len == 0 || len > max_value) {
      // The MTU shrank under a running transfer: sending would truncate silently.
      last_result_ = CommandResult::MtuChanged;
      abortTransfer();
      return;
    }
    // Not subscribed yet, or no connection: try again on a later poll.
    if (!sendNotification(notification_, len)) break;
    ++notifications_sent_;
    // Nothing touched pending_ during the send (events were queued): advance past `seq`.
    if (pending_[0].from == pending_[0].to) {
      for (size_t i = 1; i < pending_count_; ++i) pending_[i - 1] = pending_[i];
      --pending_count_;
    } else {
      ++pending_[0].from;
    }
    applyQueued();
  }
  applyQueued();
  if (state_ == DeviceState::Transferring && pending_count_ == 0) settle();  // held until ACK
}

// ---------------------------------------------------------------------------------------
// Status and display

namespace {

// Spelled out rather than cast: the core's enums and the wire's values are separate lists.
frame_spec::StatusImu statusImuOf(ImuKind kind) {
  switch (kind) {
    case ImuKind::Lsm9ds1: return frame_spec::StatusImu::Lsm9ds1;
    case ImuKind::Bmi270Bmm150: return frame_spec::StatusImu::Bmi270Bmm150;
    case ImuKind::None: break;
  }
  return frame_spec::StatusImu::Unknown;
}

frame_spec::StatusHighG statusHighGOf(HighGKind kind) {
  switch (kind) {
    case HighGKind::Adxl375: return frame_spec::StatusHighG::Adxl375;
    case HighGKind::H3lis331dl: return frame_spec::StatusHighG::H3lis331dl;
    case HighGKind::None: break;
  }
  return frame_spec::StatusHighG::None;
}

}  // namespace

void Device::statusBytes(uint8_t out[kStatusBytes]) const {
  frame_spec::DeviceStatus st = {};
  st.status_version = frame_spec::kStatusVersion;
  st.state = static_cast<uint8_t>(state_);
  st.battery_pct = battery_pct_;
  memcpy(st.firmware, identity_.firmware, sizeof st.firmware);
  st.mtu = link_.connected() ? link_.mtu() : 23;
  st.captures_held = heldCount();
  const CaptureSlot* oldest = store_.oldestHeld();
  st.oldest_capture_id = oldest ? oldest->header.capture_id : kNoCapture;
  if (continuous() && !oldestThrow(&st.oldest_capture_id)) st.oldest_capture_id = kNoCapture;
  st.last_result = static_cast<uint8_t>(last_result_);
  st.last_peak_speed_cmps = last_peak_cmps_;
  st.imu = static_cast<uint8_t>(statusImuOf(boot_.imu));
  st.highg = static_cast<uint8_t>(statusHighGOf(boot_.highg));
  st.free_heap_bytes = frame_spec::freeHeapField(boot_.free_heap_bytes);
  // Version 3: the mode, and the store that holds throws until they are synced: in button mode
  // the RAM slots (mirrored to flash when a vault is attached), in continuous mode the session
  // vault; full = a new throw would not be kept; storage_error = a detected throw was lost to
  // the flash (or did not fit a region) since continuous mode started.
  const bool full = continuous() ? session_vault_->full() : store_.full();
  st.vault_flags = static_cast<uint8_t>((mode_ == frame_spec::DeviceMode::Continuous ? frame_spec::spec::kVaultFlagContinuous : 0) |
                                        (full ? frame_spec::spec::kVaultFlagFull : 0) |
                                        (continuous() && storage_error_ ? frame_spec::spec::kVaultFlagStorageError : 0));
  st.vault_capacity = static_cast<uint8_t>(continuous() ? session_vault_->capacity() : kCaptureSlots);
  frame_spec::statusEncode(st, out);
}

void Device::publishIfChanged() {
  uint8_t status[kStatusBytes];
  statusBytes(status);
  if (status_published_ && memcmp(status, published_status_, kStatusBytes) == 0) return;
  memcpy(published_status_, status, kStatusBytes);
  status_published_ = true;
  sendStatus(status, kStatusBytes);
}

void Device::updateDisplay(uint32_t now_ms) {
  ScreenInfo info;
  memset(&info, 0, sizeof info);  // padding too: screens are compared with memcmp
  info.captures_held = heldCount();
  info.connected = link_.connected();
  info.peak_speed_cmps = last_peak_cmps_;
  switch (state_) {
    case DeviceState::Idle: info.screen = Screen::Idle; break;
    case DeviceState::Stabilising: {
      info.screen = Screen::Stabilising;
      const uint32_t elapsed = now_ms - phase_start_ms_;
      const uint32_t left_ms = elapsed >= settings_.stabilise_ms ? 0 : settings_.stabilise_ms - elapsed;
      info.seconds_left = static_cast<uint16_t>((left_ms + 999) / 1000);
      break;
    }
    case DeviceState::Capturing: info.screen = Screen::Capturing; break;
    case DeviceState::Processing: info.screen = Screen::Processing; break;
    case DeviceState::Ready: info.screen = Screen::Ready; break;
    case DeviceState::Transferring: {
      info.screen = Screen::Transferring;
      if (encoder_ && pending_count_ > 0) {
        const uint32_t total = encoder_->notificationCount();
        info.percent = static_cast<uint8_t>(pending_[pending_count_ - 1].from * 100u / total);
      }
      break;
    }
    case DeviceState::Acknowledged: info.screen = Screen::Acknowledged; break;
    case DeviceState::Error: info.screen = Screen::Idle; break;
  }
  // Continuous mode with every region held: a throw now would not be kept (the phone must sync).
  if (continuous() && session_vault_->full() && (state_ == DeviceState::Idle || state_ == DeviceState::Ready)) {
    info.screen = Screen::VaultFull;
  }
  if (showing_busy_) {
    if (static_cast<int32_t>(now_ms - busy_until_ms_) < 0) {
      info.screen = Screen::Busy;
    } else {
      showing_busy_ = false;
    }
  }
  if (screen_shown_ && memcmp(&info, &shown_, sizeof info) == 0) return;
  memcpy(&shown_, &info, sizeof info);
  screen_shown_ = true;
  display_.show(info);
}

}  // namespace core
}  // namespace moladis

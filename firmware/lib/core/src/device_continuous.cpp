// Continuous mode of the device (device.h, set_mode 1; firmware/VAULT.md): every IMU sample goes
// into a ring and the detector; a window the detector cuts is copied into the work slot, run
// through the pipeline a button capture runs through (reversed when no still opens it), kept in
// the session vault (compressed, record-then-head) and its summary published on `throws`.
// Held throws are sent from the vault: start_transfer loads one into the work slot and sends the
// usual session stream, the right ACK or delete_throw forgets it.
//
// Timing on the device: the pipeline (up to ~1.8 s at 64 MHz) and the vault's flash erase and
// programming (5 page erases of ~85 ms) run in one stretch right after the closing still, while
// nobody reads the IMU: its FIFO (67 ms) overflows and the samples of that stretch are lost. The
// time stamps show the gap and the detector starts over after it (kStreamGapUs): the athlete is
// walking back to the ring, no throw is cut across the gap, and no erase ever runs while a throw
// could be in progress (VAULT.md "Flash erase stalls").
//
// Latency (closing still -> the number on the phone, bench/device-latency.md): the number goes
// out in a status notification (last_peak_speed_cmps, state still `processing`, captures_held not
// yet counting it) as soon as the pipeline has it, before the put; the throw's summary on `throws`
// follows the put, so a summary still always means a throw held in flash (SPEC 7.1), and a power
// cut or a failed put in between leaves a number the status never said was kept. The put itself
// only programs: the region it takes was erased ahead, 100 ms after the previous throw's summary.
#include <string.h>

#include <new>

#include "moladis/core/device.h"

namespace moladis {
namespace core {

using frame_spec::SessionEncoder;

namespace {

// Readings taken per poll: the FIFO's 32 and some, so a poll that found a backlog catches up
// while buttons and BLE events still get their turn.
constexpr int kReadingsPerPoll = 64;

// The erase ahead waits this long after a throw's summary: the radio sends that notification at
// the next connection event (<= 50 ms at the slowest interval the bench considers), and a page
// erase halts the CPU, its interrupts included, for ~85 ms. Still well inside the walk back.
constexpr uint32_t kEraseAheadDelayMs = 100;

// The sampler, the session vault's table and the add-on ring's state sit at the start of the
// ring slot's trajectory array (idle in continuous mode); the rest of that array extends the
// ring beyond the slot's own sample array. With the high-g add-on, the IMU ring keeps only what
// it needs (plus kImuRingSpare) of that rest, and the add-on's ring takes the other part and
// the ring slot's own HighGWindow (idle too: a window is cut into the work slot's).
constexpr uint32_t roundUp8(uint32_t n) { return (n + 7u) / 8u * 8u; }
constexpr uint32_t kTrajBytes = sizeof(frame_spec::TrajectorySample) * kTrajSamples;
constexpr uint32_t kSamplerBytes = roundUp8(sizeof(ContinuousSampler));
constexpr uint32_t kVaultBytes = roundUp8(sizeof(SessionVault));
constexpr uint32_t kHighGRingAt = kSamplerBytes + kVaultBytes;
constexpr uint32_t kLentBytes = kHighGRingAt + roundUp8(sizeof(HighGRing));
constexpr uint32_t kRingExtraSamples = (kTrajBytes - kLentBytes) / sizeof(PackedSample);
static_assert(kLentBytes <= kTrajBytes, "the sampler and the vault must fit the ring slot's trajectory array");
static_assert(alignof(SessionVault) <= 8, "placed at an 8-byte boundary");
static_assert(alignof(HighGRing) <= 8, "placed at an 8-byte boundary");
static_assert(kCaptureSamples + kRingExtraSamples >= ContinuousSampler::ringSamplesNeeded(),
              "the ring must still hold a window's first sample when the detector cuts it");
static_assert(alignof(ContinuousSampler) <= 8, "the trajectory array is alignas(8)");

constexpr uint32_t kImuRingSpare = 16;
constexpr uint32_t kImuRingExtraWithHighG =
    ContinuousSampler::ringSamplesNeeded() - kCaptureSamples + kImuRingSpare;
static_assert(kImuRingExtraWithHighG <= kRingExtraSamples, "the IMU ring's part of the lent array");
constexpr uint32_t kHighGRingExtraBytes = kTrajBytes - kLentBytes - kImuRingExtraWithHighG * sizeof(PackedSample);
constexpr uint32_t kHighGRingSamples = HighGRing::capacityFor(sizeof(HighGWindow) + kHighGRingExtraBytes);
// A window is cut up to kDetectLookahead samples after its end, so the add-on's ring must reach
// back as far as the IMU's (ringSamplesNeeded at 476 Hz: 6.10 s, 1,221 bins of 5 ms), plus the
// readings drained ahead of the IMU's in a poll (64 at 800 Hz: 80 ms, 16 bins) and the open bin.
constexpr uint32_t kHighGRingSamplesNeeded =
    (ContinuousSampler::ringSamplesNeeded() * 1000000ull / kOdrHz + kHighGStoredPeriodUs - 1) / kHighGStoredPeriodUs +
    16 + 1;
static_assert(kHighGRingSamples >= kHighGRingSamplesNeeded, "the add-on's ring must reach back to a window's start");

// The add-on's readings into its ring (64 at most a call: 80 ms at 800 Hz, as drainHighG).
void drainHighGInto(HighGAccel* part, HighGRing* ring) {
  HighGReading r;
  for (int i = 0; i < 64 && part->read(&r); ++i) ring->push(r);
}

// us from raw sample 0 to sample `index` (the steps between, as the pipeline's clock).
int32_t windowTimeUs(const PackedSample* raw, uint32_t index) {
  uint32_t t = 0;
  for (uint32_t i = 1; i <= index; ++i) t += raw[i].dt_us;
  return static_cast<int32_t>(t);
}

// Where the add-on's part of a window ends (highg.h highGCutEndUs), from its raw samples.
int32_t addonEndUs(const PackedSample* raw, uint32_t count, int16_t clip_counts) {
  for (uint32_t k = count; k-- > 0;) {
    for (int i = 0; i < 3; ++i) {
      if (raw[k].accel[i] >= clip_counts || raw[k].accel[i] <= -clip_counts) {
        return highGCutEndUs(windowTimeUs(raw, count - 1), windowTimeUs(raw, k));
      }
    }
  }
  return highGCutEndUs(windowTimeUs(raw, count - 1), -1);
}

}  // namespace

CommandResult Device::enterContinuous() {
  if (session_flash_ == nullptr) return CommandResult::BadRange;
  // Both slots become the device's: a held button capture must be synced first.
  if (filling_ != nullptr || store_.heldCount() > 0) return CommandResult::Busy;
  CaptureSlot* work = store_.beginCapture();
  CaptureSlot* ring = store_.beginCapture();
  if (work == nullptr || ring == nullptr) {
    if (work != nullptr) store_.release(work);
    return CommandResult::Busy;
  }
  closeTransfer();
  work_ = work;
  ring_slot_ = ring;
  uint8_t* traj = reinterpret_cast<uint8_t*>(ring->traj);
  sampler_ = new (traj) ContinuousSampler(imu_.config());
  HighGRing* addon = new (traj + kHighGRingAt) HighGRing();  // no storage (a no-op) without the add-on
  if (highg_ != nullptr) {
    sampler_->attachRing(ring->raw, kCaptureSamples, traj + kLentBytes, kImuRingExtraWithHighG);
    addon->attach(reinterpret_cast<uint8_t*>(&ring->highg), sizeof ring->highg,
                  traj + kLentBytes + kImuRingExtraWithHighG * sizeof(PackedSample), kHighGRingExtraBytes);
  } else {
    sampler_->attachRing(ring->raw, kCaptureSamples, traj + kLentBytes, kRingExtraSamples);
  }
  // Mounted again each time: it reads every region's head and checks its body (what a reset or
  // a power loss left is held again).
  session_vault_ = new (traj + kSamplerBytes) SessionVault(*session_flash_, session_regions_);
  session_vault_->mount();
  loaded_id_ = kNoCapture;
  storage_error_ = false;
  phase_start_ms_ = clock_.nowMs() - kEraseAheadDelayMs;  // the first erase ahead is due at once
  // Ids continue after the newest the vault holds (from before a reset), so none is given twice.
  uint16_t ids[kSessionVaultRegionsMax];
  const uint8_t held = session_vault_->listOldestFirst(ids, kSessionVaultRegionsMax);
  if (held > 0 && static_cast<int16_t>(ids[held - 1] - next_capture_id_) >= 0) {
    setNextCaptureId(static_cast<uint16_t>(ids[held - 1] + 1));
  }
  settle();
  return CommandResult::Ok;
}

void Device::leaveContinuous() {
  if (!continuous()) return;
  closeTransfer();
  sampler_->~ContinuousSampler();
  sampler_ = nullptr;
  ring_slot_->highg.reset();  // its bytes were the add-on's ring
  session_vault_->~SessionVault();
  session_vault_ = nullptr;
  store_.release(work_);
  store_.release(ring_slot_);
  work_ = nullptr;
  ring_slot_ = nullptr;
  loaded_id_ = kNoCapture;
  settle();
}

uint8_t Device::heldCount() const { return continuous() ? session_vault_->held() : store_.heldCount(); }

bool Device::oldestThrow(uint16_t* throw_id) const {
  return continuous() ? session_vault_->oldest(throw_id) : false;
}

void Device::pollContinuous(uint32_t now_ms) {
  if (state_ == DeviceState::Processing) {
    processWindow();
    return;
  }
  // phase_start_ms_ (a button capture's) is, in continuous mode, when the newest summary went out.
  if (session_vault_->eraseAheadDue() && now_ms - phase_start_ms_ >= kEraseAheadDelayMs) {
    // A stall of ~0.43 s (5 page erases): the IMU's FIFO overflows, the time stamps show the gap
    // and the detector starts over after it, as after every put (VAULT.md "Flash erase stalls").
    if (!session_vault_->eraseAhead()) ++vault_failures_;  // the next put erases again
    return;
  }
  ImuReading r;
  DetectWindow w;
  for (int i = 0; i < kReadingsPerPoll && imu_.read(&r); ++i) {
    if (sampler_->onReading(r, &w)) {
      // The add-on's readings up to now into its ring first: its window is cut with the IMU's.
      if (highg_ != nullptr) drainHighGInto(highg_, highGRing());
      // Copied out before another reading can overwrite its start in the ring.
      takeWindow(w, now_ms, r.timestamp_us);
      break;
    }
  }
  if (highg_ != nullptr) drainHighGInto(highg_, highGRing());
  if (state_ == DeviceState::Transferring) pollTransfer();
}

HighGRing* Device::highGRing() {
  return reinterpret_cast<HighGRing*>(reinterpret_cast<uint8_t*>(ring_slot_->traj) + kHighGRingAt);
}

void Device::takeWindow(const DetectWindow& w, uint32_t now_ms, uint32_t newest_us) {
  if (w.candidate) {
    // reach_defer (detect.h): the forward window cut at the reach goes into the work slot now,
    // while the ring still holds its start; nothing is processed until the detector says
    // whether a closing still replaces it. The work slot is the only RAM that can hold it
    // (~57 KB; ram_budget.sh leaves ~20.5 KB after BLE.begin()), and flash cannot: a program
    // or an erase stalls the IMU past its FIFO, and the gap would restart the detector
    // (kStreamGapUs) before the closing still it waits for. start_transfer and resend say
    // Busy while it waits (Device::candidateWaits), so nothing else writes the work slot.
    loadWindow(w, now_ms, newest_us);  // a failure leaves sample_count 0: lost when taken
    if (state_ == DeviceState::Transferring) settle();  // loadWindow stopped that stream
    return;
  }
  // No flag in RAM says the candidate is in the work slot (ram_budget.sh's margin is ~25 B):
  // loadWindow left its sample count there, and nothing wrote the slot since.
  const bool in_work = w.from_candidate && loaded_id_ == kNoCapture && work_->sample_count == w.end - w.start + 1;
  if (session_vault_->full()) {
    // Nothing held is overwritten: this throw is not kept, the OLED and status say full.
    ++throws_refused_;
    vibration_.play(Vibration::Refused, now_ms);
    return;
  }
  if (w.from_candidate ? !in_work : !loadWindow(w, now_ms, newest_us)) {
    ++throws_lost_;  // the ring had lost the window's start
    settle();
    return;
  }
  // Processing runs on the next poll, so the status notify and the OLED say so first.
  state_ = DeviceState::Processing;
}

bool Device::candidateWaits() const { return continuous() && sampler_->detector().holdsCandidate(); }

bool Device::loadWindow(const DetectWindow& w, uint32_t now_ms, uint32_t newest_us) {
  // The work slot holds the window from now on: a stream being sent from it stops (the app
  // sees the state change and starts that transfer again; the throw is still in the vault).
  closeTransfer();
  loaded_id_ = kNoCapture;
  CaptureSlot& slot = *work_;
  slot.sample_count = 0;
  const uint32_t count = w.end - w.start + 1;
  const uint32_t since_start_us = sampler_->microsSince(w.start);
  if (!sampler_->copyWindow(w, slot.raw)) return false;
  frame_spec::SessionHeader& h = slot.header;
  h = sensorHeader(imu_.config(), calibration_);
  memcpy(h.device_id, identity_.device_id, sizeof h.device_id);
  memcpy(h.firmware, identity_.firmware, sizeof h.firmware);
  h.capture_id = kNoCapture;  // given when it is kept, so swings use no id
  h.start_uptime_ms = now_ms - since_start_us / 1000u;
  h.start_unix_ms = time_known_ ? unix_ms_at_uptime_zero_ + h.start_uptime_ms : 0;
  slot.sample_count = count;
  slot.long_gaps = 0;
  for (uint32_t i = 1; i < count; ++i) slot.long_gaps += slot.raw[i].dt_us == 0xFFFFu ? 1 : 0;
  slot.traj_count = 0;
  slot.crc32 = 0;
  slot.transfer_chunk_bytes = 0;
  slot.summary = CaptureSummary{};
  slot.highg.reset();
  if (highg_ != nullptr) {
    // The add-on's samples of the same span (its time stamps against the window's raw sample 0),
    // forward, into the work slot's window: the throw carries them as a button capture does.
    const uint32_t n = highGRing()->cut(newest_us - since_start_us,
                                        addonEndUs(slot.raw, count, imu_.config().accel_clip_counts), &slot.highg);
    if (n > 0) highGHeaderFill(highg_->config(), n, &h);
  }
  // No still opens the window (the athlete swung straight into the turn): the pipeline runs it
  // from its closing still backwards (detect.h), as `moladis detect` does. The samples stay in
  // measured order in the slot, the vault and the stream; the header says end-anchored (SPEC 4.7).
  window_reversed_ = !w.has_opening_still;
  window_core_first_ = w.core_start - w.start;
  window_core_last_ = w.core_end - w.start;
  if (window_reversed_) h.flags = static_cast<uint8_t>(h.flags | frame_spec::kFlagEndAnchored);
  return true;
}

void Device::processWindow() {
  CaptureSlot& slot = *work_;
  frame_spec::SessionHeader& h = slot.header;
  h.sample_count = slot.sample_count;
  if (!runPipeline(slot, false)) {
    ++throws_lost_;
    settle();
    return;
  }
  const CaptureSummary& s = slot.summary;
  if (!detectAccepts(kDefaultDetectSettings, s)) {
    ++windows_gated_;  // a swing, not a throw (server/moladis/detect/README.md)
    settle();
    return;
  }
  h.capture_id = next_capture_id_;
  const frame_spec::Signature* signature = signer_.sign(store_.indexOf(&slot), &h, slot);  // SPEC 13
  SessionEncoder hasher(h, slot, frame_spec::kChunkBytesMax);
  hasher.setSignature(signature);
  if (!hasher.begin().ok()) {
    ++throws_lost_;  // only a step above 65535 us gets here, and the detector cuts none
    settle();
    return;
  }
  slot.crc32 = hasher.crc32();
  // The number on the phone now, before the put's ~0.3 s: the status promises no throw held (its
  // state stays `processing`, captures_held unchanged); the summary after the put does.
  last_peak_cmps_ = speedCmps(s.peak_speed_mps);
  publishIfChanged();
  VaultThrowMeta meta = {};
  float release_s = s.peak_time_s;  // forward time (runPipeline)
  if (detectOpenEnd(s)) {
    // A still missing at one end or both: a speed peak far from the turn's whip is not the
    // release (detect.h).
    const uint32_t whip = detectWhipPeak(slot.raw, window_core_first_, window_core_last_,
                                         kDefaultDetectSettings.turn_box_n);
    const uint32_t k = detectWhipRelease(kDefaultDetectSettings, whip, s.peak_index, 0, slot.sample_count - 1);
    if (k != s.peak_index) release_s = static_cast<float>(windowTimeUs(slot.raw, k)) * 1e-6f;
  }
  throwSummaryOf(slot, true, release_s, meta.summary);
  meta.stream_crc32 = slot.crc32;
  // Blocking (program, ~0.1 s on the nRF52840; +0.43 s of erase when no erase ahead ran): once
  // it returns the throw survives a power loss. The pipeline's scratch is idle now: it stages the compressed record.
  const VaultPut put = session_vault_->put(h.capture_id, h, s, slot.raw, slot.sample_count,
                                           reinterpret_cast<uint8_t*>(&scratch_), sizeof scratch_, meta, &slot.highg);
  if (put != VaultPut::Ok) {
    // Full cannot happen (checked when the window was cut); TooBig or a flash error: the throw
    // is lost, and status says so (storage_error) until continuous mode is entered again.
    if (put == VaultPut::Full) {
      ++throws_refused_;
    } else {
      ++throws_lost_;
      storage_error_ = true;
    }
    settle();
    return;
  }
  next_capture_id_ = static_cast<uint16_t>(next_capture_id_ + 1);
  if (next_capture_id_ == kNoCapture) next_capture_id_ = 1;
  ++throws_kept_;
  loaded_id_ = h.capture_id;  // the work slot holds its stream: sending it needs no reload
  last_peak_cmps_ = speedCmps(s.peak_speed_mps);
  vibration_.play(Vibration::CaptureDone, clock_.nowMs());
  state_ = DeviceState::Ready;
  publishThrowValue(meta.summary);
  phase_start_ms_ = clock_.nowMs();  // the erase ahead waits kEraseAheadDelayMs after this

}

CaptureSlot* Device::heldThrow(uint16_t throw_id) {
  if (!session_vault_->holds(throw_id)) return nullptr;
  if (loaded_id_ == throw_id) return work_;
  closeTransfer();
  loaded_id_ = kNoCapture;
  CaptureSlot& slot = *work_;
  uint8_t* staging = reinterpret_cast<uint8_t*>(&scratch_);
  if (!session_vault_->load(throw_id, &slot.header, &slot.summary, slot.raw, kCaptureSamples, staging,
                            sizeof scratch_, &slot.highg)) {
    return nullptr;
  }
  VaultThrowInfo info = {};
  session_vault_->info(throw_id, &info);
  slot.sample_count = info.sample_count;
  slot.traj_count = 0;
  slot.transfer_chunk_bytes = 0;
  if (!slot.header.hasHighG()) slot.highg.reset();  // else load() filled it
  // The vault keeps the samples, not the trajectory: the same pipeline on the same samples
  // gives it back (and the same summary), so the stream is the one the throw had when kept.
  if (!runPipeline(slot, true)) return nullptr;
  const frame_spec::Signature* signature = signer_.sign(store_.indexOf(&slot), &slot.header, slot);
  SessionEncoder hasher(slot.header, slot, frame_spec::kChunkBytesMax);
  hasher.setSignature(signature);
  if (!hasher.begin().ok()) return nullptr;
  slot.crc32 = hasher.crc32();
  loaded_id_ = throw_id;
  return work_;
}

bool Device::runPipeline(CaptureSlot& slot, bool from_vault) {
  if (!slot.header.isEndAnchored()) {
    pipelineRun(slot, scratch_);
    return true;
  }
  // From the closing still backwards, then the samples back in measured order, copied again
  // from where they came (the ring, or the vault) rather than reversed twice (continuous.h).
  // The add-on's window turns with them (its view only: highg.h HighGWindow::reversed).
  if (slot.header.hasHighG()) slot.highg.reversed(windowTimeUs(slot.raw, slot.sample_count - 1));
  detectReverseSamples(slot.raw, slot.sample_count, slot.header.calibration.gyro_bias);
  pipelineRun(slot, scratch_);
  slot.highg.forward();
  const CaptureSummary reversed_summary = slot.summary;
  bool restored = false;
  if (from_vault) {
    uint8_t* staging = reinterpret_cast<uint8_t*>(&scratch_);
    frame_spec::SessionHeader header;
    CaptureSummary kept;
    restored = session_vault_->load(slot.header.capture_id, &header, &kept, slot.raw, kCaptureSamples, staging,
                                    sizeof scratch_);
  } else {
    restored = sampler_->copyLastWindow(slot.raw);
  }
  if (!restored) return false;
  slot.summary = reversed_summary;
  static_assert(sizeof(PipelineScratch) >= sizeof(frame_spec::TrajectorySample) * kTrajSamples,
                "the pipeline's scratch holds the trajectory while it is turned forward");
  return detectForwardResult(&slot, reinterpret_cast<frame_spec::TrajectorySample*>(&scratch_), kTrajSamples);
}

CommandResult Device::ackThrow(uint16_t throw_id, uint32_t crc32) {
  if (!session_vault_->holds(throw_id)) return CommandResult::NoSuchCapture;
  uint32_t expected = 0;
  if (loaded_id_ == throw_id) {
    expected = work_->crc32;
  } else {
    VaultThrowMeta meta = {};
    if (!session_vault_->meta(throw_id, &meta)) return CommandResult::NoSuchCapture;
    expected = meta.stream_crc32;
  }
  if (crc32 != expected) return CommandResult::CrcMismatch;
  return forgetThrow(throw_id);
}

CommandResult Device::forgetThrow(uint16_t throw_id) {
  if (!session_vault_->holds(throw_id)) return CommandResult::NoSuchCapture;
  if (loaded_id_ == throw_id) {
    if (transfer_slot_ == work_) closeTransfer();
    loaded_id_ = kNoCapture;
  }
  if (!session_vault_->remove(throw_id)) {
    // A flash error: the throw stays held (and listed); the app may try again.
    ++vault_failures_;
    storage_error_ = true;
    return CommandResult::Busy;
  }
  acknowledged();
  return CommandResult::Ok;
}

CommandResult Device::listThrows() {
  uint16_t ids[kSessionVaultRegionsMax];
  const uint8_t n = session_vault_->listOldestFirst(ids, kSessionVaultRegionsMax);
  for (uint8_t i = 0; i < n; ++i) {
    VaultThrowMeta meta = {};
    if (session_vault_->meta(ids[i], &meta)) publishThrowValue(meta.summary);
  }
  return CommandResult::Ok;
}

}  // namespace core
}  // namespace moladis

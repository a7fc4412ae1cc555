// How a clip finds its place on the capture's time axis (issue 21).
//
// Three clocks meet here, all brought to the page's performance.now() (ms):
// - the device's: it has no clock of its own until SET_TIME gives it our wall clock; every
//   capture after that carries `start_unix_ms`, the device clock at its first sample. The page
//   notes performance.now() before and after the SET_TIME write (with response): the device
//   set its clock somewhere in between, so the midpoint is off by at most half that round trip
//   (plus the device's crystal drift since, ~20 ppm: 1 ms in a minute).
// - without SET_TIME (the clock never set, start_unix_ms = 0): the arrival of the "capturing"
//   status notification stands for the first sample, late by one BLE connection interval or
//   so (7.5-50 ms).
// - the camera's: each VideoFrame's timestamp, brought to performance.now() by FrameClock.
//
// Wall clock (Date.now) is used only as the unit the device speaks; the sums are done on
// performance.now(), which is monotonic (Date.now jumps when the phone corrects its time).

export type SyncMethod = "set_time" | "status_arrival";

export interface SetTimeTie {
  /** The unix_ms written in SET_TIME. */
  unix_ms: number;
  /** performance.now() just before the write and once it was acknowledged. */
  before_perf_ms: number;
  after_perf_ms: number;
}

export interface CaptureStart {
  /** performance.now() at the capture's first sample. */
  perf_ms: number;
  method: SyncMethod;
  /** How far off it may be, from what the tie itself tells (half the SET_TIME round trip). */
  bound_ms: number;
}

/** Where the capture's first sample was on performance.now(), or null when neither tie applies. */
export function captureStartPerf(
  start_unix_ms: number,
  tie: SetTimeTie | null,
  capturingArrival_perf_ms: number | null,
): CaptureStart | null {
  if (start_unix_ms > 0 && tie) {
    const set_perf = (tie.before_perf_ms + tie.after_perf_ms) / 2;
    return { perf_ms: set_perf + (start_unix_ms - tie.unix_ms), method: "set_time", bound_ms: (tie.after_perf_ms - tie.before_perf_ms) / 2 };
  }
  if (capturingArrival_perf_ms !== null) return { perf_ms: capturingArrival_perf_ms, method: "status_arrival", bound_ms: 50 };
  return null;
}

/**
 * Brings camera frame timestamps (µs, on whatever base the browser uses) to performance.now().
 *
 * Chromium stamps a camera frame with its capture time; the base of that stamp is not
 * specified. Each frame's arrival (performance.now() in the track reader) is its capture
 * plus a delay that is never negative, so the smallest (arrival - stamp) seen is the base
 * difference plus the smallest delivery delay. When the stamps already count on the page's
 * clock (their difference from arrival is a small positive number), they are used as they are:
 * the camera's own capture time beats any estimate from arrivals.
 */
export class FrameClock {
  private minDiff_ms = Infinity;
  private samples = 0;

  /** Feed every frame: its timestamp (µs) and performance.now() when the reader got it. */
  observe(timestamp_us: number, arrival_perf_ms: number): void {
    this.minDiff_ms = Math.min(this.minDiff_ms, arrival_perf_ms - timestamp_us / 1000);
    this.samples++;
  }

  /** True when the stamps are on performance.now() already (0..1000 ms before arrival). */
  get onPageClock(): boolean {
    return this.samples > 0 && this.minDiff_ms >= 0 && this.minDiff_ms < 1000;
  }

  /** performance.now() of the frame with this timestamp. */
  perf_ms(timestamp_us: number): number {
    if (this.samples === 0) throw new Error("FrameClock: no frame observed yet");
    return this.onPageClock ? timestamp_us / 1000 : timestamp_us / 1000 + this.minDiff_ms;
  }
}

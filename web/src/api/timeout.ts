// A request that gives up: the signal of an AbortController that its own timer holds. Not
// AbortSignal.timeout(): Node's timer holds that signal only weakly, so whether it fires depends
// on what else holds the signal (a Request follows its signal through a weak reference too).
export async function withTimeout<T>(timeout_ms: number, call: (signal: AbortSignal) => Promise<T>): Promise<T> {
  const controller = new AbortController();
  const timer = setTimeout(() => controller.abort(new DOMException(`timed out after ${timeout_ms} ms`, "TimeoutError")), timeout_ms);
  try {
    return await call(controller.signal);
  } finally {
    clearTimeout(timer);
  }
}

// Uploads give up after a time that grows with their size: a slow field link at 10 kB/s still
// finishes. The retry is safe: throws go up by client UUID, clips by content.
export const UPLOAD_TIMEOUT_BASE_MS = 30_000;
export const UPLOAD_TIMEOUT_MS_PER_BYTE = 0.1;

export function uploadTimeout_ms(bytes: number): number {
  return UPLOAD_TIMEOUT_BASE_MS + UPLOAD_TIMEOUT_MS_PER_BYTE * bytes;
}

// A small test runner: named tests, run in order, each with a fresh failure record; the last
// line of output is "N passed, N failed" (the form CI reads).
export type TestFn = () => Promise<void>;

export interface Result {
  name: string;
  ok: boolean;
  ms: number;
  error?: string;
}

export const results: Result[] = [];

export class AssertionError extends Error {
  override readonly name = "AssertionError";
}

export function expect(condition: unknown, message: string): asserts condition {
  if (!condition) throw new AssertionError(message);
}

export function expectEqual<T>(actual: T, expected: T, what: string): void {
  const a = JSON.stringify(actual);
  const e = JSON.stringify(expected);
  if (a !== e) throw new AssertionError(`${what}: expected ${e}, got ${a}`);
}

/** Tests whose first run timed out and whose second run passed: printed at the end, so a
 * slow-machine flake is visible without failing CI, while a test that cannot pass fails twice. */
export const flaky: { name: string; firstError: string }[] = [];

// Only a timeout is retried (something did not happen in time on a loaded machine); a wrong
// value, a missing element after the page settled or a crash fails at once.
const TIMEOUT = /timed out after \d+ ms|Timeout \d+ms exceeded/;

export async function runTest(name: string, fn: TestFn): Promise<boolean> {
  const start = Date.now();
  process.stdout.write(`  ${name} ... `);
  let firstError: string | null = null;
  for (let attempt = 1; attempt <= 2; attempt++) {
    try {
      await fn();
      const ms = Date.now() - start;
      results.push({ name, ok: true, ms });
      if (firstError !== null) flaky.push({ name, firstError });
      process.stdout.write(`ok (${(ms / 1000).toFixed(1)} s)${firstError !== null ? " on the second run (the first timed out: see 'flaky' below)" : ""}\n`);
      return true;
    } catch (error) {
      const message = error instanceof Error ? (error.stack ?? error.message) : String(error);
      if (attempt === 1 && TIMEOUT.test(message)) {
        firstError = message.split("\n")[0]!;
        process.stdout.write(`timed out (${firstError.slice(0, 160)}), running it again ... `);
        continue;
      }
      const ms = Date.now() - start;
      results.push({ name, ok: false, ms, error: message });
      process.stdout.write(`FAILED (${(ms / 1000).toFixed(1)} s)\n    ${message.split("\n").slice(0, 6).join("\n    ")}\n`);
      return false;
    }
  }
  return false;
}

export async function waitFor<T>(what: string, fn: () => Promise<T | null | undefined | false>, timeout_ms = 15_000, every_ms = 100): Promise<T> {
  const deadline = Date.now() + timeout_ms;
  let last: unknown = null;
  for (;;) {
    try {
      const value = await fn();
      if (value) return value;
    } catch (error) {
      last = error;
    }
    if (Date.now() > deadline) throw new AssertionError(`timed out after ${timeout_ms} ms waiting for ${what}${last ? ` (last error: ${(last as Error).message})` : ""}`);
    await new Promise((r) => setTimeout(r, every_ms));
  }
}

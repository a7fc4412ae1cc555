// The thesis device's framing, alone: quiet for idle_ms means the throw is over.
import { expect, it } from "vitest";
import { Emitter } from "../app/emitter";
import type { LegacyEvents } from "./legacy-link";
import { ThesisAdapter, type ThesisLink } from "./thesis-adapter";

class FakeLegacy extends Emitter<LegacyEvents> {
  readonly name = "Arduino";
  closed = 0;
  disconnect(): void {
    this.closed++;
  }
}

const sample = (i: number) => new TextEncoder().encode(String(i).padStart(20, "0"));

it("one capture log per burst of notifications, with every sample in order", async () => {
  const link = new FakeLegacy();
  const adapter = new ThesisAdapter(link as unknown as ThesisLink, 40);
  const logs: Uint8Array[] = [];
  const progress: number[] = [];
  adapter.on("capture", (log) => logs.push(log));
  adapter.on("progress", (n) => progress.push(n));
  for (let i = 0; i < 5; i++) link.emit("data", sample(i));
  expect(logs).toHaveLength(0); // not over until it goes quiet
  await new Promise((r) => setTimeout(r, 80));
  expect(logs).toHaveLength(1);
  expect(logs[0]!.length).toBe(5 * 22); // u16 length + 20 bytes per sample (SPEC §8)
  expect(new TextDecoder().decode(logs[0]!.subarray(2, 22))).toBe("00000000000000000000");
  expect(progress).toEqual([1, 2, 3, 4, 5]);
  link.emit("data", sample(9));
  await new Promise((r) => setTimeout(r, 80));
  expect(logs).toHaveLength(2); // the next throw starts a new log
  expect(logs[1]!.length).toBe(22);
});

it("close() drops a half-received throw and disconnects", async () => {
  const link = new FakeLegacy();
  const adapter = new ThesisAdapter(link as unknown as ThesisLink, 20);
  const logs: Uint8Array[] = [];
  adapter.on("capture", (log) => logs.push(log));
  link.emit("data", sample(1));
  adapter.close();
  await new Promise((r) => setTimeout(r, 50));
  expect(logs).toHaveLength(0);
  expect(link.closed).toBe(1);
});

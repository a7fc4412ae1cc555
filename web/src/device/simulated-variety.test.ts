// Issue 23: the simulated device's throws are marked as simulated at the source and differ from
// one another (four devsim recordings, taken in turn), so a slip never saves "the same 21.09".
import { readFileSync } from "node:fs";
import { describe, expect, it } from "vitest";
import { CaptureTransfer } from "../capture/transfer";
import { decodeCaptureLog, encodeCaptureLog } from "../frame-spec";
import { SIMULATED_LOG_URLS } from "../capture/simulated-captures";
import { MoladisLink } from "./moladis-link";
import { SIMULATED_DEVICE_ID, SimulatedDevice } from "./simulated-device";

const logs = SIMULATED_LOG_URLS.map((url) => new Uint8Array(readFileSync(new URL(`../../public${url}`, import.meta.url))));

async function captures(n: number, from: Uint8Array[] = logs) {
  const phases_ms = [5, 10, 5] as const;
  const device = new SimulatedDevice(from, { perTick: 64, tick_ms: 1, phases_ms });
  const link = new MoladisLink(device);
  await link.connect();
  const out = [];
  try {
    for (let i = 0; i < n; i++) {
      await link.send({ op: "start_capture" });
      await new Promise((resolve) => setTimeout(resolve, 40));
      out.push((await new CaptureTransfer(link, { idle_ms: 60, firstNotification_ms: 60 }).run()).session);
      await new Promise((resolve) => setTimeout(resolve, 320)); // acknowledged -> idle
    }
  } finally {
    device.dispose();
  }
  return out;
}

describe("simulated device throws", () => {
  it("marks every capture with the reserved device id and varies speed and clipping", async () => {
    const sessions = await captures(5);
    expect(sessions.map((s) => s.header.device_id)).toEqual(Array(5).fill(SIMULATED_DEVICE_ID));
    const peaks_mmps = sessions.map((s) => Math.max(...s.trajectory.map((t) => t[6]!)));
    expect(new Set(peaks_mmps.slice(0, 4)).size).toBe(4); // four different throws
    expect(peaks_mmps[4]).toBe(peaks_mmps[0]); // then round again
    expect(new Set(sessions.map((s) => s.header.accel_range_g))).toEqual(new Set([16, 8])); // one at +-8 g clips
  }, 20_000);

  it("sends a log as it is (tests use it as a stand-in for a real device)", async () => {
    const real = decodeCaptureLog(logs[0]!);
    const unmarked = encodeCaptureLog({ header: { ...real.header, device_id: "1032547698ba" }, raw: real.raw, trajectory: real.trajectory }, real.transport.chunk_bytes);
    const [session] = await captures(1, [unmarked]);
    expect(session!.header.device_id).toBe("1032547698ba");
  }, 20_000);
});

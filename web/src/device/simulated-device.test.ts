// The simulated device keeps time like the firmware: SET_TIME sets its clock and the next
// capture's header carries it (SPEC §4.1 start_unix_ms), so a simulated throw is dated now.
import { describe, expect, it } from "vitest";
import { decodeCaptureLog, encodeCaptureLog, type Session } from "../frame-spec";
import { makeHeader } from "../frame-spec/test-support";
import { CaptureTransfer, type TransferLink } from "../capture/transfer";
import { MoladisLink } from "./moladis-link";

/** The link alone, without DeviceConnection's reconnection (these tests never drop it). */
function noReconnection(link: MoladisLink): TransferLink {
  return {
    get connected() {
      return link.connected;
    },
    send: (command) => link.send(command),
    readStatus: () => link.readStatus(),
    on: ((event: string, listener: (value: unknown) => void) => (event === "data" || event === "status" ? link.on(event, listener) : () => {})) as TransferLink["on"],
  };
}
import { SimulatedDevice } from "./simulated-device";

const OLD_STAMP_MS = 1_765_584_000_000n; // 13 Dec 2025, as the bundled log was made

function bundledLog(): Uint8Array {
  const header = { ...makeHeader({ sampleCount: 120, hasMag: false, rawPerFrame: 16, trajPerFrame: 16, trajStride: 1 }), capture_id: 7, start_unix_ms: OLD_STAMP_MS };
  const raw = Array.from({ length: 120 }, (_, i) => [i === 0 ? 0 : 2100, i, -i, 2048, 1, -1, 3]);
  const trajectory = Array.from({ length: 120 }, (_, i) => [i, 2 * i, 3, 0, 0, 0, i * 10]);
  return encodeCaptureLog({ header, raw, trajectory } as Omit<Session, "end" | "transport">, 120);
}

async function captureAfter(setTime_ms: bigint | null) {
  const phases_ms = [30, 40, 10] as const;
  const device = new SimulatedDevice(bundledLog(), { perTick: 8, tick_ms: 1, phases_ms });
  const link = new MoladisLink(device);
  await link.connect();
  if (setTime_ms !== null) await link.send({ op: "set_time", unix_ms: setTime_ms });
  const sentAt_ms = Date.now();
  await link.send({ op: "start_capture" });
  await new Promise((resolve) => setTimeout(resolve, phases_ms[0] + phases_ms[1] + phases_ms[2] + 40));
  try {
    const result = await new CaptureTransfer(noReconnection(link), { idle_ms: 60 }).run();
    return { result, device, sentAt_ms, stabilise_ms: phases_ms[0] };
  } finally {
    device.dispose();
  }
}

describe("SimulatedDevice clock", () => {
  it("stamps a capture made after SET_TIME with the clock it was given, at its first sample", async () => {
    const anHourAgo = BigInt(Date.now() - 3_600_000); // not Date.now(): the device's clock is what it was told
    const { result, sentAt_ms, stabilise_ms } = await captureAfter(anHourAgo);
    const stamp = Number(result.session.header.start_unix_ms);
    const expected = sentAt_ms - 3_600_000 + stabilise_ms; // the device clock runs an hour behind
    expect(Math.abs(stamp - expected)).toBeLessThan(250);
    // The re-stamped capture is whole: it decodes, and the ACK carries its (new) CRC.
    expect(decodeCaptureLog(result.log).header.start_unix_ms).toBe(BigInt(stamp));
    expect(result.session.raw).toHaveLength(120);
  });

  it("acknowledges the re-stamped capture with its new CRC and frees it", async () => {
    const { result, device } = await captureAfter(BigInt(Date.now()));
    const ack = device.commands.find((c) => c.op === "ack");
    expect(ack).toEqual({ op: "ack", capture_id: 7, crc32: result.session.end.crc32 });
    const original = decodeCaptureLog(bundledLog()).end.crc32;
    expect(result.session.end.crc32).not.toBe(original);
  });

  it("keeps the log's own stamp when no SET_TIME arrived (the spec's clock-not-set case)", async () => {
    const { result } = await captureAfter(null);
    expect(result.session.header.start_unix_ms).toBe(OLD_STAMP_MS);
  });
});

// The capture glue end to end in one process: simulated device -> MoladisLink (GATT) ->
// CaptureTransfer (reassembly, resend, resume, integrity, ACK).
import { describe, expect, it } from "vitest";
import { encodeCaptureLog, type Session } from "../frame-spec";
import { makeHeader } from "../frame-spec/test-support";
import { DeviceConnection } from "../device/connection";
import { MoladisLink } from "../device/moladis-link";
import { SimulatedDevice, type SimulatedDeviceOptions } from "../device/simulated-device";
import { CaptureTransfer, type TransferOptions } from "./transfer";

function captureLog(sampleCount: number, chunkBytes: number): Uint8Array {
  const header = { ...makeHeader({ sampleCount, hasMag: false, rawPerFrame: 16, trajPerFrame: 16, trajStride: 1 }), capture_id: 42 };
  const raw = Array.from({ length: sampleCount }, (_, i) => [i === 0 ? 0 : 2100, i % 300, -i % 200, 2048, 10, -10, i % 50]);
  const trajectory = Array.from({ length: sampleCount }, (_, i) => {
    const a = i / 50;
    return [Math.round(1000 * Math.cos(a)), Math.round(1000 * Math.sin(a)), Math.round(i / 2), 0, 0, 0, Math.round(i * 30)];
  });
  return encodeCaptureLog({ header, raw, trajectory } as Omit<Session, "end" | "transport">, chunkBytes);
}

const LOG = captureLog(400, 242);

/** The transfer through DeviceConnection, which owns the reconnection (set_time left out of
 * `commands`: the connection sends it at every set-up). */
async function transfer(options: SimulatedDeviceOptions, log = LOG, transferOptions: TransferOptions = {}) {
  const device = new SimulatedDevice(log, { heldAtStart: 1, perTick: 8, tick_ms: 1, ...options });
  const connection = new DeviceConnection(new MoladisLink(device), { reconnectDelays_ms: [5, 10, 20] });
  await connection.open();
  const t = new CaptureTransfer(connection, { idle_ms: 60, ...transferOptions });
  const notes: string[] = [];
  t.on("note", (n) => notes.push(n));
  try {
    const result = await t.run();
    return { result, device: { commands: device.commands.filter((c) => c.op !== "set_time") }, notes, connection };
  } finally {
    connection.close();
    device.dispose();
  }
}

function seqsIn(log: Uint8Array): number[] {
  const seqs: number[] = [];
  for (let o = 0; o < log.length; ) {
    const len = log[o]! | (log[o + 1]! << 8);
    seqs.push(log[o + 2]! | (log[o + 3]! << 8));
    o += 2 + len;
  }
  return seqs;
}

describe("CaptureTransfer", () => {
  it("receives a whole capture, checks it and acknowledges it last, with its CRC", async () => {
    const { result, device } = await transfer({});
    expect(result.session.raw).toHaveLength(400);
    expect(result.log).toEqual(LOG);
    const ops = device.commands.map((c) => c.op);
    expect(ops).toEqual(["start_transfer", "ack"]);
    expect(device.commands.at(-1)).toEqual({ op: "ack", capture_id: 42, crc32: result.session.end.crc32 });
  });

  it("asks again for dropped notifications and gets a complete log", async () => {
    const { result, device, notes } = await transfer({ dropOnce: [3, 17, 18] });
    const resends = device.commands.filter((c) => c.op === "resend");
    expect(resends).toEqual([
      { op: "resend", capture_id: 42, from_seq: 3, to_seq: 3 },
      { op: "resend", capture_id: 42, from_seq: 17, to_seq: 18 },
    ]);
    expect(notes.some((n) => n.includes("3, 17-18"))).toBe(true);
    expect(result.session.raw).toHaveLength(400);
    // resent notifications sit where they arrived: after the ones sent the first time
    const seqs = seqsIn(result.log);
    expect(seqs.slice(-3)).toEqual([3, 17, 18]);
    expect(device.commands.at(-1)?.op).toBe("ack");
  });

  it("asks for a lost last notification after the link goes quiet", async () => {
    const total = seqsIn(LOG).length;
    const { device } = await transfer({ dropOnce: [total - 1] });
    expect(device.commands.filter((c) => c.op === "resend")).toEqual([
      { op: "resend", capture_id: 42, from_seq: total - 1, to_seq: 0xffff },
    ]);
  });

  it("reconnects after a disconnect mid-transfer and resumes from the first missing seq", async () => {
    const { result, device, notes } = await transfer({ disconnectAfterSeq: 5 });
    const ops = device.commands.map((c) => c.op);
    expect(ops).toEqual(["start_transfer", "resend", "ack"]);
    expect(device.commands[1]).toEqual({ op: "resend", capture_id: 42, from_seq: 6, to_seq: 0xffff });
    expect(notes).toContain("reconnected: resuming from notification 6");
    expect(result.progress.reconnects).toBe(1);
    expect(result.session.raw).toHaveLength(400);
  });

  it("starts over when the reconnection negotiates a smaller MTU (the chunks no longer line up)", async () => {
    const { result, device, notes } = await transfer({ disconnectAfterSeq: 5, mtuAfterReconnect: 23 });
    expect(device.commands.map((c) => c.op)).toEqual(["start_transfer", "start_transfer", "ack"]);
    expect(notes).toContain("the new link has a smaller MTU (23): starting the transfer again");
    expect(result.session.raw).toHaveLength(400);
  });

  it("never acknowledges a capture that did not arrive whole", async () => {
    const device = new SimulatedDevice(LOG, { heldAtStart: 1, perTick: 8, tick_ms: 1, dropOnce: [4] });
    const link = new MoladisLink(device);
    const connection = new DeviceConnection(link);
    await connection.open();
    // a device that ignores RESEND: notification 4 never comes
    const original = link.send.bind(link);
    link.send = async (cmd) => (cmd.op === "resend" ? undefined : original(cmd));
    const t = new CaptureTransfer(connection, { idle_ms: 20, firstNotification_ms: 20, maxResendRounds: 3 });
    await expect(t.run()).rejects.toThrow(/did not send notifications 4/);
    expect(device.commands.some((c) => c.op === "ack")).toBe(false);
    connection.close();
    device.dispose();
  });
});

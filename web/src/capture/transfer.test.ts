// The capture glue end to end in one process: simulated device -> MoladisLink (GATT) ->
// CaptureTransfer (reassembly, resend, resume, integrity, ACK).
import { describe, expect, it } from "vitest";
import { encodeCaptureLog, type Session } from "../frame-spec";
import { makeHeader } from "../frame-spec/test-support";
import { DeviceConnection } from "../device/connection";
import { MoladisLink } from "../device/moladis-link";
import { SimulatedDevice, type SimulatedDeviceOptions } from "../device/simulated-device";
import { CaptureTransfer, type TransferLink, type TransferOptions } from "./transfer";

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

/** A TransferLink stand-in that records every call in order and answers from a capture log;
 * `firstDelay_ms` holds back the first notification after START_TRANSFER (a slow wristband). */
function recordingLink(log: Uint8Array, firstDelay_ms: number) {
  const values: Uint8Array[] = [];
  for (let o = 0; o < log.length; ) {
    const len = log[o]! | (log[o + 1]! << 8);
    values.push(log.slice(o + 2, o + 2 + len));
    o += 2 + len;
  }
  const calls: string[] = [];
  const listeners: Record<string, ((v: unknown) => void)[]> = {};
  const emit = (event: string, value: unknown) => (listeners[event] ?? []).forEach((l) => l(value));
  let held = 1;
  const status = () => ({ status_version: 2, state: held ? "ready" : "idle", battery_pct: 80, firmware: "1.0.0", mtu: 247, captures_held: held, oldest_capture_id: held ? 42 : 0xffff, last_result: "ok", last_peak_speed_cmps: 0xffff }) as never;
  const link: TransferLink = {
    connected: true,
    async send(command) {
      calls.push(command.op);
      if (command.op === "start_transfer") setTimeout(() => values.forEach((v) => emit("data", v)), firstDelay_ms);
      if (command.op === "ack") held = 0; // and, like a quiet wristband, no status notification
    },
    async readStatus() {
      calls.push("read_status");
      return status();
    },
    on: ((event: string, listener: (v: unknown) => void) => {
      (listeners[event] ??= []).push(listener);
      return () => {};
    }) as TransferLink["on"],
  };
  return { link, calls };
}

describe("CaptureTransfer timing and the status after the ACK (issue 19)", () => {
  it("reads the status after the ACK, so the page stops showing a capture held (defect 7)", async () => {
    const { link, calls } = recordingLink(LOG, 0);
    const statuses: number[] = [];
    const wrapped: TransferLink = { ...link, connected: true, readStatus: async () => { const s = await link.readStatus(); statuses.push(s.captures_held); return s; } };
    await new CaptureTransfer(wrapped, { idle_ms: 60 }).run();
    expect(calls.slice(-2)).toEqual(["ack", "read_status"]);
    expect(statuses.at(-1)).toBe(0);
  });

  it("a slow first notification gets no RESEND: the first ask waits for a real gap (defect 8)", async () => {
    const { link, calls } = recordingLink(LOG, 400);
    const result = await new CaptureTransfer(link, { idle_ms: 60 }).run();
    expect(calls.filter((c) => c === "resend")).toEqual([]);
    expect(result.progress.duplicatesDropped).toBe(0);
  });

  it("a first notification that never comes is asked for after firstNotification_ms", async () => {
    const { link, calls } = recordingLink(LOG, 10_000);
    const t = new CaptureTransfer(link, { idle_ms: 20, firstNotification_ms: 80, maxResendRounds: 1 });
    const started = Date.now();
    await expect(t.run()).rejects.toThrow(/did not send notifications 0 to the end after 1 requests/);
    expect(calls.filter((c) => c === "resend")).toHaveLength(1);
    expect(Date.now() - started).toBeGreaterThanOrEqual(150); // two waits of 80 ms, not 20
  });
});

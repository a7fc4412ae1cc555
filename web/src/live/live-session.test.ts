// The live view's state with several wristbands: binding, pulling on its own (oldest first, and
// again after the wristband comes back), reassign, delete with undo. The wristbands are ports
// holding real capture logs (the frame codec encodes and decodes them), without Bluetooth.
import { describe, expect, it } from "vitest";
import { Emitter } from "../app/emitter";
import type { TransferResult } from "../capture/transfer";
import type { ConnectionState } from "../device/connection";
import { DeviceError } from "../device/device-error";
import { decodeCaptureLog, encodeCaptureLog, type DeviceState, type Session, type Status } from "../frame-spec";
import { makeSession } from "../frame-spec/test-support";
import { memoryBindings, type Binding } from "./bindings";
import { LiveSession, type LiveDeps, type LiveThrow } from "./live-session";
import { captureThrowId } from "./throw-identity";
import { holdsThrow, type StoreBeforeAck, type WristbandEvents, type WristbandPort } from "./wristband";

function capture(captureId: number, deviceId: string): { log: Uint8Array; session: Session } {
  const s = makeSession({ sampleCount: 12, seed: captureId });
  const log = encodeCaptureLog({ ...s, header: { ...s.header, capture_id: captureId, device_id: deviceId } }, 64);
  return { log, session: decodeCaptureLog(log) };
}

/** A wristband holding captures, oldest first; ACKed (removed) only after `store` resolved. */
class FakeWristband extends Emitter<WristbandEvents> implements WristbandPort {
  state: ConnectionState = "idle";
  held: { log: Uint8Array; session: Session }[] = [];
  pulls: number[] = [];
  /** Make the next pulls fail (the link went before the ACK): the capture stays held. */
  failNext = 0;
  /** The ACK of the next pull is lost after the phone stored it: the capture stays held. */
  loseNextAck = false;
  deviceState: DeviceState = "idle";

  /** The header's device_id: 12 hex digits from the Bluetooth id. */
  readonly deviceId: string;

  constructor(readonly id: string, readonly name = id) {
    super();
    this.deviceId = Array.from(id, (c) => c.charCodeAt(0).toString(16)).join("").padEnd(12, "0").slice(0, 12);
  }

  async open(): Promise<void> {
    this.setState("ready");
    this.sendStatus();
  }

  /** The wristband found a throw (or was out of range while it did). */
  throwNow(captureId: number): void {
    this.held.push(capture(captureId, this.deviceId));
    if (this.state === "ready") this.sendStatus();
  }

  setState(state: ConnectionState): void {
    this.state = state;
    this.emit("state", state);
  }

  sendStatus(): void {
    const oldest = this.held[0]?.session.header.capture_id ?? 0xffff;
    this.emit("status", { status_version: 1, state: this.held.length ? "ready" : this.deviceState, battery_pct: 77, firmware: "1.0.0", mtu: 247, captures_held: this.held.length, oldest_capture_id: oldest, last_result: "ok", last_peak_speed_cmps: 0xffff });
  }

  async pullOldest(store: StoreBeforeAck): Promise<TransferResult> {
    const oldest = this.held[0];
    if (!oldest) throw new DeviceError("protocol", "no capture held");
    this.pulls.push(oldest.session.header.capture_id);
    await new Promise((r) => setTimeout(r, 2));
    if (this.failNext > 0) {
      this.failNext--;
      throw new DeviceError("disconnected", "the link dropped during the transfer");
    }
    await store(oldest.log, oldest.session);
    if (this.loseNextAck) this.loseNextAck = false;
    else this.held.shift();
    this.sendStatus(); // the transfer reads the status after the ACK
    return { log: oldest.log, session: oldest.session, captureId: oldest.session.header.capture_id, lastNotification_ms: 0, progress: {} as TransferResult["progress"] };
  }

  reconnectNow(): void {}
  close(): void {
    this.setState("idle");
  }
}

const ANA: Binding = { athlete_id: 1, athlete_name: "Ana" };
const BEN: Binding = { athlete_id: 2, athlete_name: "Ben" };

function harness(overrides: Partial<LiveDeps> = {}) {
  const stored: { entry: LiveThrow; log: Uint8Array }[] = [];
  const reassigned: { id: string; to: number }[] = [];
  const removed: string[] = [];
  const bindings = memoryBindings();
  const session = new LiveSession({
    bindings,
    store: async (entry, log) => void stored.push({ entry, log }),
    reassign: async (entry, to) => void reassigned.push({ id: entry.id, to: to.athlete_id }),
    remove: async (entry) => void removed.push(entry.id),
    throwId: captureThrowId,
    peakOf: (s) => s.header.capture_id / 10,
    undo_ms: 40,
    retry_ms: 30,
    ...overrides,
  });
  return { session, stored, reassigned, removed, bindings };
}

const settle = (ms = 40) => new Promise((r) => setTimeout(r, ms));

async function until(what: string, fn: () => boolean, timeout_ms = 2000): Promise<void> {
  const end = Date.now() + timeout_ms;
  while (!fn()) {
    if (Date.now() > end) throw new Error(`timed out waiting for ${what}`);
    await settle(5);
  }
}

describe("LiveSession", () => {
  it("pulls nothing from an unbound wristband, then everything it holds, oldest first, once bound", async () => {
    const { session, stored, bindings } = harness();
    const band = new FakeWristband("band-a");
    band.throwNow(5);
    band.throwNow(6);
    await session.add(band);
    await settle();
    expect(stored).toHaveLength(0);
    expect(session.wristbands[0]!.captures_held).toBe(2);
    session.bind("band-a", ANA);
    await until("two throws stored", () => stored.length === 2);
    expect(stored.map((s) => s.entry.capture_id)).toEqual([5, 6]);
    expect(stored.every((s) => s.entry.athlete_id === ANA.athlete_id)).toBe(true);
    expect(band.held).toHaveLength(0);
    expect(bindings.get("band-a")).toEqual(ANA);
    expect(session.wristbands[0]).toMatchObject({ captures_held: 0, battery_pct: 77, pulling: false, error: null });
  });

  it("remembers a binding: a wristband seen again starts bound and is pulled at once", async () => {
    const { session, stored, bindings } = harness();
    bindings.set("band-a", BEN);
    const band = new FakeWristband("band-a");
    band.throwNow(9);
    await session.add(band);
    await until("the held throw stored", () => stored.length === 1);
    expect(stored[0]!.entry).toMatchObject({ athlete_id: BEN.athlete_id, athlete_name: "Ben", capture_id: 9, wristband_id: "band-a" });
  });

  it("keeps two wristbands' throws apart, each under its own athlete, without a tap", async () => {
    const { session, stored } = harness();
    const a = new FakeWristband("band-a");
    const b = new FakeWristband("band-b");
    await session.add(a);
    await session.add(b);
    session.bind("band-a", ANA);
    session.bind("band-b", BEN);
    a.throwNow(1);
    b.throwNow(1); // the same capture id on two wristbands is two throws
    a.throwNow(2);
    await until("three throws stored", () => stored.length === 3);
    const byAthlete = (id: number) => stored.filter((s) => s.entry.athlete_id === id).map((s) => s.entry.capture_id).sort();
    expect(byAthlete(ANA.athlete_id)).toEqual([1, 2]);
    expect(byAthlete(BEN.athlete_id)).toEqual([1]);
    expect(new Set(stored.map((s) => s.entry.id)).size).toBe(3);
    expect(session.throws.map((t) => t.wristband_id).filter((w) => w === "band-b")).toHaveLength(1);
  });

  it("holds off while a wristband is out of range and syncs what it kept when it is back, oldest first", async () => {
    const { session, stored } = harness();
    const a = new FakeWristband("band-a");
    await session.add(a);
    session.bind("band-a", ANA);
    a.setState("reconnecting");
    a.throwNow(3);
    a.throwNow(4);
    await settle();
    expect(stored).toHaveLength(0);
    expect(a.pulls).toEqual([]);
    a.setState("ready");
    a.sendStatus(); // the set-up after a reconnection reads the status
    await until("both kept throws stored", () => stored.length === 2);
    expect(stored.map((s) => s.entry.capture_id)).toEqual([3, 4]);
  });

  it("tries again after a failed pull and keeps the capture until stored; a lost ACK gives one throw, not two", async () => {
    const { session, stored } = harness();
    const a = new FakeWristband("band-a");
    await session.add(a);
    session.bind("band-a", ANA);
    a.failNext = 1;
    a.loseNextAck = true;
    a.throwNow(8);
    await until("the error shown", () => session.wristbands[0]!.error !== null);
    expect(session.wristbands[0]!.error).toContain("a throw is still on the wristband: the link dropped during the transfer");
    await until("the capture freed", () => a.held.length === 0);
    expect(a.pulls).toEqual([8, 8, 8]); // failed, stored (ACK lost), stored again (same id)
    expect(stored).toHaveLength(1);
    expect(session.throws).toHaveLength(1);
  });

  it("does not start a transfer while the wristband is capturing or sending", () => {
    const status = (state: DeviceState, held: number): Status => ({ status_version: 1, state, battery_pct: 50, firmware: "1.0.0", mtu: 247, captures_held: held, oldest_capture_id: held ? 1 : 0xffff, last_result: "ok", last_peak_speed_cmps: 0xffff });
    expect(holdsThrow(status("ready", 1))).toBe(true);
    expect(holdsThrow(status("idle", 2))).toBe(true);
    expect(holdsThrow(status("acknowledged", 1))).toBe(true);
    expect(holdsThrow(status("ready", 0))).toBe(false);
    for (const busy of ["stabilising", "capturing", "processing", "transferring"] as const) expect(holdsThrow(status(busy, 1))).toBe(false);
  });

  it("moves a throw to another athlete, and puts it back on screen when the move fails", async () => {
    let fail = false;
    const h = harness({
      reassign: async (entry, to) => {
        if (fail) throw new Error("server answered 403");
        h.reassigned.push({ id: entry.id, to: to.athlete_id });
      },
    });
    const a = new FakeWristband("band-a");
    await h.session.add(a);
    h.session.bind("band-a", ANA);
    a.throwNow(1);
    await until("stored", () => h.stored.length === 1);
    const id = h.session.throws[0]!.id;
    await h.session.reassign(id, BEN);
    expect(h.reassigned).toEqual([{ id, to: BEN.athlete_id }]);
    expect(h.session.throws[0]).toMatchObject({ athlete_id: BEN.athlete_id, athlete_name: "Ben" });
    const problems: string[] = [];
    h.session.on("problem", (p) => problems.push(p));
    fail = true;
    await expect(h.session.reassign(id, ANA)).rejects.toThrow("server answered 403");
    expect(h.session.throws[0]).toMatchObject({ athlete_id: BEN.athlete_id, athlete_name: "Ben" });
    expect(problems).toEqual(["the throw stays with Ben: server answered 403"]);
  });

  it("deletes with undo: Undo in the window keeps it, the window running out deletes it", async () => {
    const { session, stored, removed } = harness();
    const a = new FakeWristband("band-a");
    await session.add(a);
    session.bind("band-a", ANA);
    a.throwNow(1);
    a.throwNow(2);
    await until("stored", () => stored.length === 2);
    const [second, first] = session.throws.map((t) => t.id) as [string, string];
    session.delete(first);
    expect(session.throws.find((t) => t.id === first)?.deleting).toBe(true);
    expect(session.undo(first)).toBe(true);
    session.delete(second);
    await settle(80);
    expect(removed).toEqual([second]);
    expect(session.throws.map((t) => t.id)).toEqual([first]);
    expect(session.throws[0]!.deleting).toBe(false);
    expect(session.undo(second)).toBe(false);
  });

  it("shows a throw again when its delete fails", async () => {
    const { session, stored } = harness({ remove: async () => Promise.reject(new Error("server not reachable")) });
    const problems: string[] = [];
    session.on("problem", (p) => problems.push(p));
    const a = new FakeWristband("band-a");
    await session.add(a);
    session.bind("band-a", ANA);
    a.throwNow(1);
    await until("stored", () => stored.length === 1);
    session.delete(session.throws[0]!.id);
    await session.flushDeletes();
    expect(session.throws).toHaveLength(1);
    expect(session.throws[0]!.deleting).toBe(false);
    expect(problems).toEqual(["the throw was not deleted: server not reachable"]);
  });

  it("stops pulling from a wristband the coach disconnected; its binding stays", async () => {
    const { session, stored, bindings } = harness();
    const a = new FakeWristband("band-a");
    await session.add(a);
    session.bind("band-a", ANA);
    session.disconnect("band-a");
    a.setState("ready");
    a.throwNow(1);
    a.sendStatus();
    await settle();
    expect(stored).toHaveLength(0);
    expect(session.wristbands).toHaveLength(0);
    expect(bindings.get("band-a")).toEqual(ANA);
  });
});

describe("captureThrowId", () => {
  it("is the same UUID for the same capture and differs between wristbands and captures", async () => {
    const one = await captureThrowId(capture(1, "a1a1a1a1a1a1").session);
    expect(one).toMatch(/^[0-9a-f]{8}-[0-9a-f]{4}-8[0-9a-f]{3}-[89ab][0-9a-f]{3}-[0-9a-f]{12}$/);
    expect(await captureThrowId(capture(1, "a1a1a1a1a1a1").session)).toBe(one);
    expect(await captureThrowId(capture(1, "b2b2b2b2b2b2").session)).not.toBe(one);
    expect(await captureThrowId(capture(2, "a1a1a1a1a1a1").session)).not.toBe(one);
  });
});

// The live view's state with several wristbands: binding, pulling on its own (oldest first, and
// again after the wristband comes back), reassign, delete with undo. The wristbands are ports
// holding real capture logs (the frame codec encodes and decodes them), without Bluetooth.
import { describe, expect, it } from "vitest";
import type { DeviceState, Status } from "../frame-spec";
import { ANA, BEN, capture, FakeWristband, harness, settle, until } from "./test-support";
import { captureThrowId } from "./throw-identity";
import { holdsThrow } from "./wristband";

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

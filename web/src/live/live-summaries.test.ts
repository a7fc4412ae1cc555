// The live view on status version 3 (SPEC §7, §7.1): a wristband that tells of each throw before
// its samples (the row appears at once with the device's speed and interval, waiting, and the
// transfer completes the same row), lists what it held when it comes back, and reports its mode
// and vault; the mode switch; a version 1/2 wristband without any of it keeps working.
import { describe, expect, it } from "vitest";
import type { Status } from "../frame-spec";
import { ANA, BEN, FakeWristband, gate, harness, settle, until } from "./test-support";
import { holdsThrow, modeByte } from "./wristband";

describe("LiveSession with throw summaries", () => {
  it("lists a detected throw at once with the device's speed and interval, waiting; the transfer completes that row", async () => {
    const { session, stored } = harness();
    const band = new FakeWristband("band-a", "band-a", { summaries: true });
    await session.add(band);
    session.bind("band-a", ANA);
    const samples = gate();
    band.gate = samples.promise;
    band.throwNow(7);
    await until("the waiting row", () => session.throws.length === 1);
    const told = session.throws[0]!;
    expect(told).toMatchObject({ waiting: true, capture_id: 7, athlete_id: ANA.athlete_id, device_peak_speed_mps: 20.07, device_peak_low_mps: 19.67, device_peak_high_mps: 20.47 });
    expect(stored).toHaveLength(0); // nothing is on the phone before the samples
    samples.open();
    await until("the samples stored", () => stored.length === 1);
    await until("the row completed", () => session.throws[0]?.waiting === false);
    expect(session.throws).toHaveLength(1);
    const done = session.throws[0]!;
    expect(done.id).toMatch(/^[0-9a-f]{8}-/);
    expect(done.id).not.toBe(told.id);
    expect(done).toMatchObject({ capture_id: 7, device_peak_speed_mps: 20.07, device_peak_low_mps: 19.67, received_ms: told.received_ms });
    expect(stored[0]!.entry.id).toBe(done.id);
    // A summary arriving late (a list_held answer) does not bring the throw back.
    band.emit("summary", { summary_version: 1, throw_id: 7, detected: true, has_interval: false, release_unix_ms: 0n, peak_speed_cmps: 2007, peak_speed_low_cmps: 0xffff, peak_speed_high_cmps: 0xffff, sample_count: 12 });
    await settle(10);
    expect(session.throws).toHaveLength(1);
  });

  it("asks a bound wristband for what it holds, when bound and again when back in range, one row per throw", async () => {
    const { session, stored } = harness();
    const band = new FakeWristband("band-a", "band-a", { summaries: true });
    band.throwNow(1);
    band.throwNow(2);
    await session.add(band);
    await settle(10);
    expect(band.listCalls).toBe(0); // unbound: nothing listed, nothing pulled
    expect(session.throws).toHaveLength(0);
    const samples = gate();
    band.gate = samples.promise;
    session.bind("band-a", BEN);
    await until("both held throws listed", () => session.throws.length === 2);
    expect(band.listCalls).toBe(1);
    expect(session.throws.map((t) => [t.capture_id, t.waiting, t.athlete_name])).toEqual([[2, true, "Ben"], [1, true, "Ben"]]);
    band.emit("summary", { summary_version: 1, throw_id: 2, detected: true, has_interval: false, release_unix_ms: 0n, peak_speed_cmps: 2102, peak_speed_low_cmps: 0xffff, peak_speed_high_cmps: 0xffff, sample_count: 12 });
    await settle(10);
    expect(session.throws).toHaveLength(2); // told twice, listed once
    expect(session.throws[0]).toMatchObject({ capture_id: 2, device_peak_speed_mps: 21.02, device_peak_low_mps: null });
    samples.open();
    await until("both stored", () => stored.length === 2);
    expect(stored.map((s) => s.entry.capture_id)).toEqual([1, 2]);
    await until("no row waiting", () => session.throws.every((t) => !t.waiting));
    expect(session.throws.map((t) => t.capture_id)).toEqual([2, 1]); // completed in place
    band.setState("reconnecting");
    band.throwNow(3); // out of range: nobody hears it
    band.setState("ready");
    band.sendStatus(); // the set-up after a reconnection reads the status
    await until("listed again after coming back", () => band.listCalls === 2);
    await until("the kept throw stored", () => stored.length === 3);
    expect(session.throws.map((t) => t.capture_id)).toEqual([3, 2, 1]);
  });

  it("never asks a version 1/2 wristband to list, and pulls from it as before", async () => {
    const { session, stored } = harness();
    const old = new FakeWristband("band-old"); // listHeld/setMode/deleteThrow would throw unknown_command
    old.throwNow(4);
    await session.add(old);
    session.bind("band-old", ANA);
    await until("stored", () => stored.length === 1);
    expect(old.listCalls).toBe(0);
    expect(session.wristbands[0]).toMatchObject({ summaries: false, mode: null, vault_capacity: null, vault_full: false, storage_error: false, error: null });
    expect(session.throws[0]).toMatchObject({ waiting: false, capture_id: 4, device_peak_low_mps: null });
  });

  it("shows the mode, held of capacity, a full vault and a storage error from a version 3 status", async () => {
    const { session } = harness();
    const band = new FakeWristband("band-a", "band-a", { summaries: true, capacity: 2 });
    await session.add(band);
    expect(session.wristbands[0]).toMatchObject({ summaries: true, mode: "continuous", vault_capacity: 2, captures_held: 0, vault_full: false, storage_error: false });
    band.throwNow(1);
    band.throwNow(2);
    band.storageError = true;
    band.sendStatus();
    expect(session.wristbands[0]).toMatchObject({ captures_held: 2, vault_full: true, storage_error: true });
  });

  it("switches the mode with set_mode and shows what the wristband then says; a refusal is reported", async () => {
    const { session } = harness();
    const band = new FakeWristband("band-a", "band-a", { summaries: true });
    await session.add(band);
    await session.setMode("band-a", "button");
    expect(band.modes).toEqual(["button"]);
    expect(session.wristbands[0]).toMatchObject({ mode: "button", switching_mode: false });
    const problems: string[] = [];
    session.on("problem", (p) => problems.push(p));
    band.refuseMode = true;
    await expect(session.setMode("band-a", "continuous")).rejects.toThrow("stayed in button");
    expect(session.wristbands[0]).toMatchObject({ mode: "button", switching_mode: false });
    expect(session.wristbands[0]!.error).toContain("the mode was not changed");
    expect(problems).toHaveLength(1);
  });

  it("deletes a waiting throw on the wristband after the undo window; Undo keeps it coming", async () => {
    const { session, stored, removed } = harness();
    const band = new FakeWristband("band-a", "band-a", { summaries: true });
    await session.add(band);
    session.bind("band-a", ANA);
    const samples = gate();
    band.gate = samples.promise;
    band.throwNow(1);
    band.throwNow(2);
    await until("two waiting rows", () => session.throws.length === 2);
    const [second, first] = session.throws as [typeof session.throws[0], typeof session.throws[0]];
    session.delete(second.id);
    session.delete(first.id);
    expect(session.undo(first.id)).toBe(true);
    await settle(80);
    expect(band.deleted).toEqual([2]);
    expect(removed).toEqual([]); // nothing was stored to remove
    expect(session.throws.map((t) => t.capture_id)).toEqual([1]);
    samples.open();
    await until("the kept one stored", () => stored.length === 1);
    expect(stored[0]!.entry.capture_id).toBe(1);
  });

  it("a waiting throw deleted while its samples arrive stays deleted, under its real id", async () => {
    const { session, stored, removed } = harness({ undo_ms: 60 });
    const band = new FakeWristband("band-a", "band-a", { summaries: true });
    await session.add(band);
    session.bind("band-a", ANA);
    const samples = gate();
    band.gate = samples.promise;
    band.throwNow(5);
    await until("waiting", () => session.throws.length === 1);
    session.delete(session.throws[0]!.id);
    samples.open();
    await until("stored", () => stored.length === 1);
    expect(session.throws[0]).toMatchObject({ waiting: false, deleting: true });
    await until("removed from the phone", () => removed.length === 1);
    expect(removed).toEqual([stored[0]!.entry.id]);
    expect(session.throws).toHaveLength(0);
  });

  it("moves a waiting throw without a server call: its samples are stored under the new athlete", async () => {
    const { session, stored, reassigned } = harness();
    const band = new FakeWristband("band-a", "band-a", { summaries: true });
    await session.add(band);
    session.bind("band-a", ANA);
    const samples = gate();
    band.gate = samples.promise;
    band.throwNow(9);
    await until("waiting", () => session.throws.length === 1);
    await session.reassign(session.throws[0]!.id, BEN);
    expect(reassigned).toEqual([]);
    samples.open();
    await until("stored", () => stored.length === 1);
    expect(stored[0]!.entry).toMatchObject({ athlete_id: BEN.athlete_id, athlete_name: "Ben", capture_id: 9 });
  });

  it("carries the summary's detected flag and release time (the wristband's clock, not the phone's) to the completed row", async () => {
    const RELEASE_MS = Date.UTC(2026, 11, 24, 7, 12, 3, 456);
    const { session, stored } = harness({ now: () => RELEASE_MS + 9_000 }); // the phone hears of it 9 s later
    const band = new FakeWristband("band-a", "band-a", { summaries: true });
    await session.add(band);
    session.bind("band-a", ANA);
    const samples = gate();
    band.gate = samples.promise;
    band.summaryOver = { 3: { detected: false, release_unix_ms: BigInt(RELEASE_MS) }, 4: { detected: true, release_unix_ms: 0n } };
    band.throwNow(3); // taken with the button, the wristband's clock set
    band.throwNow(4); // found by the wristband, its clock never set
    await until("both waiting", () => session.throws.length === 2);
    expect(session.throws.map((t) => [t.capture_id, t.detected, t.release_unix_ms, t.received_ms])).toEqual([
      [4, true, null, RELEASE_MS + 9_000],
      [3, false, RELEASE_MS, RELEASE_MS + 9_000],
    ]);
    samples.open();
    await until("both stored", () => stored.length === 2);
    await until("both completed", () => session.throws.every((t) => !t.waiting));
    expect(session.throws.map((t) => [t.capture_id, t.detected, t.release_unix_ms])).toEqual([[4, true, null], [3, false, RELEASE_MS]]);
    expect(stored.map((s) => [s.entry.capture_id, s.entry.detected, s.entry.release_unix_ms])).toEqual([[3, false, RELEASE_MS], [4, true, null]]);
    // A wristband without summaries (status v1/v2) says neither.
    const old = new FakeWristband("band-old");
    old.throwNow(5);
    await session.add(old);
    session.bind("band-old", BEN);
    await until("the old one's throw stored", () => stored.length === 3);
    expect(session.throws[0]).toMatchObject({ capture_id: 5, detected: null, release_unix_ms: null });
  });

  it("a throw under an id used before on this page (the wristband was reset) is told and listed; the same throw told again is not", async () => {
    const { session, stored } = harness();
    const band = new FakeWristband("band-a", "band-a", { summaries: true });
    await session.add(band);
    session.bind("band-a", ANA);
    band.throwNow(1);
    await until("throw 1 stored", () => stored.length === 1);
    await until("its row completed", () => session.throws[0]?.waiting === false);
    // The same throw told again (a late list_held answer, or an ACK lost and the link back): no row.
    band.emit("summary", band.summaryOf(band.made[0]!));
    await settle(10);
    expect(session.throws).toHaveLength(1);
    // The wristband is reset (its ids start again): its new throw 1 is another throw.
    const samples = gate();
    band.gate = samples.promise;
    band.throwNow(1, { seed: 101, sampleCount: 16 });
    await until("the new throw 1 listed from its summary", () => session.throws.some((t) => t.waiting && t.capture_id === 1));
    expect(session.throws[0]).toMatchObject({ waiting: true, capture_id: 1, device_peak_speed_mps: 20.01 });
    samples.open();
    await until("the new throw 1 stored", () => stored.length === 2);
    await until("no row waiting", () => session.throws.every((t) => !t.waiting));
    expect(session.throws).toHaveLength(2);
    expect(new Set(stored.map((s) => s.entry.id)).size).toBe(2);
  });

  it("shows the number a processing status brings as storing, apart from the rows, until the held throw's summary", async () => {
    // The firmware (device_continuous.cpp processWindow) sends the new peak in a status while it
    // still says `processing`, before the vault put; the summary after the put is the held throw.
    const { session } = harness();
    const band = new FakeWristband("band-a", "band-a", { summaries: true });
    await session.add(band);
    session.bind("band-a", ANA);
    const processing = (cmps: number): Status => ({ ...band.status(), state: "processing", last_peak_speed_cmps: cmps });
    band.emit("status", processing(1850)); // the window was cut: the previous throw's number
    expect(session.wristbands[0]!.storing_peak_mps).toBeNull();
    band.emit("status", processing(2007)); // the pipeline ran
    expect(session.wristbands[0]!.storing_peak_mps).toBe(20.07);
    expect(session.throws).toHaveLength(0); // not a row: nothing is held yet
    band.throwNow(7);
    await until("the waiting row", () => session.throws.length === 1);
    expect(session.wristbands[0]!.storing_peak_mps).toBeNull();
    // A put that failed: the state leaves processing with no summary, and the number goes.
    band.emit("status", processing(2007));
    band.emit("status", processing(2210));
    expect(session.wristbands[0]!.storing_peak_mps).toBe(22.1);
    band.emit("status", { ...band.status(), state: "ready", vault_storage_error: true });
    expect(session.wristbands[0]!.storing_peak_mps).toBeNull();
    // A dry swing gated after the pipeline keeps the old number: nothing to show.
    band.emit("status", processing(2007));
    band.emit("status", processing(2007));
    expect(session.wristbands[0]!.storing_peak_mps).toBeNull();
  });

  it("does not take the number of a page that joined mid-processing for a new throw", async () => {
    const { session } = harness();
    const band = new FakeWristband("band-a", "band-a", { summaries: true });
    const plain = band.status.bind(band);
    band.status = () => ({ ...plain(), state: "processing", last_peak_speed_cmps: 1990 }); // its first status
    await session.add(band);
    session.bind("band-a", ANA);
    band.sendStatus();
    expect(session.wristbands[0]!.storing_peak_mps).toBeNull();
    // The first throw after a boot: no number before (0xFFFF), then this throw's.
    band.status = () => ({ ...plain(), state: "ready" });
    band.sendStatus();
    band.emit("status", { ...plain(), state: "processing", last_peak_speed_cmps: 0xffff });
    band.emit("status", { ...plain(), state: "processing", last_peak_speed_cmps: 1990 });
    expect(session.wristbands[0]!.storing_peak_mps).toBe(19.9);
  });

  it("drops rows still waiting when the wristband says it holds nothing (deleted elsewhere)", async () => {
    const { session } = harness();
    const band = new FakeWristband("band-a", "band-a", { summaries: true });
    await session.add(band);
    session.bind("band-a", ANA);
    band.gate = gate().promise; // never opens
    band.throwNow(3);
    await until("waiting", () => session.throws.length === 1);
    band.held = [];
    band.sendStatus();
    expect(session.throws).toHaveLength(0);
  });
});

describe("holdsThrow on status version 3", () => {
  const v3 = (over: Partial<Status>): Status => ({
    status_version: 3, state: "idle", battery_pct: 50, firmware: "1.0.0", mtu: 247, captures_held: 1, oldest_capture_id: 4, last_result: "ok", last_peak_speed_cmps: 0xffff,
    imu: "LSM9DS1", highg: "none", free_heap_bytes: 0, mode: "continuous", vault_capacity: 22, vault_full: false, vault_storage_error: false, ...over,
  });
  it("a held throw waits in either mode, also with the vault full or failing; not while busy or when none is named", () => {
    expect(holdsThrow(v3({}))).toBe(true);
    expect(holdsThrow(v3({ mode: "button", state: "ready" }))).toBe(true);
    expect(holdsThrow(v3({ captures_held: 22, vault_full: true }))).toBe(true);
    expect(holdsThrow(v3({ vault_storage_error: true }))).toBe(true);
    expect(holdsThrow(v3({ captures_held: 0, oldest_capture_id: 0xffff }))).toBe(false);
    expect(holdsThrow(v3({ oldest_capture_id: 0xffff }))).toBe(false);
    for (const state of ["stabilising", "capturing", "processing", "transferring"] as const) expect(holdsThrow(v3({ state }))).toBe(false);
  });
  it("writes the mode byte SPEC §6 gives", () => {
    expect(modeByte("button")).toBe(0);
    expect(modeByte("continuous")).toBe(1);
    expect(() => modeByte("worn" as never)).toThrow("expected one of button, continuous, got worn");
  });
});

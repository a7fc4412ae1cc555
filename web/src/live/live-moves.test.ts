// A throw the coach moves to another athlete while its samples are being stored on the phone
// (the row was told of by its summary, the samples came, the write to the phone's database is
// under way): it must end up under the athlete the row shows, on the phone and on the server.
import "fake-indexeddb/auto";
import { describe, expect, it } from "vitest";
import { getThrow, openThrowDb, type StoredThrow } from "../storage/throw-db";
import { UploadQueue, type UploadOutcome } from "../storage/upload-queue";
import type { LiveThrow } from "./live-session";
import { liveStore } from "./live-store";
import { ANA, BEN, FakeWristband, gate, harness, until } from "./test-support";

const CY = { athlete_id: 3, athlete_name: "Cy" };

/** A band bound to Ana whose throw 9 is told of, then whose samples arrive at once. */
async function toldThrow(session: ReturnType<typeof harness>["session"]): Promise<FakeWristband> {
  const band = new FakeWristband("band-a", "band-a", { summaries: true });
  await session.add(band);
  session.bind("band-a", ANA);
  band.throwNow(9);
  return band;
}

describe("moving a throw while its samples are being stored", () => {
  it("the row, and what the phone keeps, follow the move made during the store", async () => {
    const writing = gate();
    const storing: LiveThrow[] = [];
    const { session, reassigned } = harness({
      store: async (entry) => {
        storing.push(entry);
        await writing.promise;
      },
    });
    await toldThrow(session);
    await until("the store under way", () => storing.length === 1);
    expect(storing[0]).toMatchObject({ athlete_id: ANA.athlete_id });
    const moving = session.reassign(session.throws[0]!.id, BEN);
    expect(session.throws[0]).toMatchObject({ athlete_id: BEN.athlete_id, athlete_name: "Ben" }); // at once on screen
    writing.open();
    await moving;
    await until("the row completed", () => session.throws[0]?.waiting === false);
    const done = session.throws[0]!;
    expect(done).toMatchObject({ athlete_id: BEN.athlete_id, athlete_name: "Ben", capture_id: 9 });
    // It was written under Ana (the move came during the write), then moved once, to Ben.
    expect(reassigned).toEqual([{ id: done.id, to: BEN.athlete_id }]);
  });

  it("two moves during the store: one move after it, to the last athlete; a move back means none", async () => {
    const writing = gate();
    let started = false;
    const { session, reassigned } = harness({
      store: async () => {
        started = true;
        await writing.promise;
      },
    });
    await toldThrow(session);
    await until("the store under way", () => started);
    const id = session.throws[0]!.id;
    const first = session.reassign(id, BEN);
    const second = session.reassign(id, CY);
    writing.open();
    await Promise.all([first, second]);
    await until("completed", () => session.throws[0]?.waiting === false);
    expect(session.throws[0]).toMatchObject({ athlete_id: CY.athlete_id });
    expect(reassigned.map((r) => r.to)).toEqual([CY.athlete_id]);

    // Another throw, moved away and back while it is stored: nothing to move afterwards.
    const again = gate();
    let startedAgain = false;
    const h = harness({
      store: async () => {
        startedAgain = true;
        await again.promise;
      },
    });
    await toldThrow(h.session);
    await until("the store under way", () => startedAgain);
    const rowId = h.session.throws[0]!.id;
    await Promise.all([h.session.reassign(rowId, BEN), h.session.reassign(rowId, ANA), (async () => again.open())()]);
    await until("completed", () => h.session.throws[0]?.waiting === false);
    expect(h.session.throws[0]).toMatchObject({ athlete_id: ANA.athlete_id });
    expect(h.reassigned).toEqual([]);
  });

  it("a move that fails after the store shows the athlete it is stored under, and says so", async () => {
    const writing = gate();
    let started = false;
    const { session } = harness({
      store: async () => {
        started = true;
        await writing.promise;
      },
      reassign: async () => {
        throw new Error("the phone's database is closed");
      },
    });
    const problems: string[] = [];
    session.on("problem", (p) => problems.push(p));
    await toldThrow(session);
    await until("the store under way", () => started);
    const moving = session.reassign(session.throws[0]!.id, BEN);
    writing.open();
    await expect(moving).rejects.toThrow("the phone's database is closed");
    expect(session.throws[0]).toMatchObject({ waiting: false, athlete_id: ANA.athlete_id, athlete_name: "Ana" });
    expect(problems).toEqual(["the throw stays with Ana: the phone's database is closed"]);
  });

  it("on the phone's real database and upload queue: stored and uploaded under the new athlete", async () => {
    const db = await openThrowDb("live-moves-db");
    const onServer = new Map<string, number>();
    const upload = async (record: StoredThrow): Promise<UploadOutcome> => {
      if (!onServer.has(record.id)) onServer.set(record.id, record.athlete_id);
      return { kind: "stored", server_throw_id: record.id };
    };
    const queue = new UploadQueue(db, upload, { base_delay_ms: 1, max_delay_ms: 1 });
    const server = {
      moveThrow: async (id: string, athlete_id: number) => void onServer.set(id, athlete_id),
      deleteThrow: async (id: string) => void onServer.delete(id),
    };
    const real = liveStore({ db, queue, implement_kg: () => 2, server });
    const writing = gate();
    let started = false;
    const { session } = harness({
      ...real,
      store: async (entry, log) => {
        started = true;
        await writing.promise; // the samples are in; the phone's write has not finished
        await real.store(entry, log);
      },
    });
    await toldThrow(session);
    await until("the store under way", () => started);
    const moving = session.reassign(session.throws[0]!.id, BEN);
    writing.open();
    await moving;
    const id = session.throws[0]!.id;
    await queue.flush({ ignoreBackoff: true });
    expect(await getThrow(db, id)).toMatchObject({ athlete_id: BEN.athlete_id, athlete_name: "Ben" });
    expect(onServer.get(id)).toBe(BEN.athlete_id);
  });
});

import "fake-indexeddb/auto";
import { afterEach, beforeEach, describe, expect, it } from "vitest";
import { allThrows, deleteThrow, openThrowDb, saveDraft, type StoredThrow, type ThrowDb } from "./throw-db";
import { backoffDelay_ms, UploadQueue, type UploadOutcome } from "./upload-queue";

let dbCounter = 0;
let db: ThrowDb;

function sample(id: string, created_ms: number): Parameters<UploadQueue["enqueue"]>[0] {
  return {
    id,
    created_ms,
    athlete_id: 7,
    athlete_name: "Ana",
    session_id: null,
    implement_kg: 2,
    measured_distance_m: null,
    notes: "",
    capture_log: new Uint8Array([3, 0, 0, 0, 1]),
    device_peak_speed_mps: 20.5,
  };
}

/** A stand-in for the server that stores each UUID once, like the real one. */
class FakeServer {
  stored = new Map<string, number>();
  calls: string[] = [];
  up = true;
  loseResponse = false;
  upload = async (record: StoredThrow): Promise<UploadOutcome> => {
    this.calls.push(record.id);
    if (!this.up) throw new TypeError("Failed to fetch");
    if (!this.stored.has(record.id)) this.stored.set(record.id, this.stored.size + 1);
    if (this.loseResponse) {
      this.loseResponse = false;
      throw new TypeError("network connection lost");
    }
    return { kind: "stored", server_throw_id: this.stored.get(record.id)! };
  };
}

class ManualClock {
  now_ms = 1_000_000;
  timers: { due: number; fn: () => void }[] = [];
  now = () => this.now_ms;
  setTimer = (fn: () => void, delay: number) => {
    const t = { due: this.now_ms + delay, fn };
    this.timers.push(t);
    return t;
  };
  clearTimer = (h: unknown) => {
    this.timers = this.timers.filter((t) => t !== h);
  };
  advance(ms: number): void {
    this.now_ms += ms;
    const due = this.timers.filter((t) => t.due <= this.now_ms);
    this.timers = this.timers.filter((t) => t.due > this.now_ms);
    for (const t of due) t.fn();
  }
}

beforeEach(async () => {
  db = await openThrowDb(`test-${++dbCounter}`);
});
afterEach(() => db.close());

describe("UploadQueue", () => {
  it("stores a throw before any upload attempt and uploads it once", async () => {
    const server = new FakeServer();
    server.up = false;
    const clock = new ManualClock();
    const queue = new UploadQueue(db, server.upload, clock);
    await queue.enqueue(sample("a", 1));
    await queue.flush();
    const rows = await allThrows(db);
    expect(rows.map((r) => [r.id, r.status, r.attempts])).toEqual([["a", "pending", 1]]);
    expect(queue.getState().pending).toBe(1);
    expect(queue.getState().lastError).toBe("Failed to fetch");

    server.up = true;
    clock.advance(60_000);
    await queue.flush();
    expect((await allThrows(db))[0]?.status).toBe("uploaded");
    expect(queue.getState().pending).toBe(0);
    expect(server.stored.size).toBe(1);
  });

  it("survives a reload: a new queue on the same database finds the waiting throws", async () => {
    const server = new FakeServer();
    server.up = false;
    const first = new UploadQueue(db, server.upload, new ManualClock());
    await first.enqueue(sample("a", 1));
    await first.enqueue(sample("b", 2));
    await first.flush();
    first.stop();
    db.close();

    db = await openThrowDb(`test-${dbCounter}`);
    server.up = true;
    const second = new UploadQueue(db, server.upload, new ManualClock());
    await second.refresh();
    expect(second.getState().pending).toBe(2);
    await second.flush({ ignoreBackoff: true });
    expect(second.getState().pending).toBe(0);
    expect([...server.stored.keys()].sort()).toEqual(["a", "b"]);
  });

  it("a retry after a lost response sends the same UUID and the server keeps one copy", async () => {
    const server = new FakeServer();
    server.loseResponse = true;
    const queue = new UploadQueue(db, server.upload, new ManualClock());
    await queue.enqueue(sample("a", 1));
    await queue.flush();
    expect((await allThrows(db))[0]?.status).toBe("pending");
    await queue.flush({ ignoreBackoff: true });
    expect(server.calls).toEqual(["a", "a"]);
    expect(server.stored.size).toBe(1);
    expect((await allThrows(db))[0]?.server_throw_id).toBe(1);
  });

  it("a draft (received, not saved yet) stays on the phone and is never uploaded until saved", async () => {
    const server = new FakeServer();
    const queue = new UploadQueue(db, server.upload, new ManualClock());
    await saveDraft(db, { id: "d", created_ms: 1, capture_log: new Uint8Array([1, 2, 3]), device_peak_speed_mps: 19 });
    await queue.flush({ ignoreBackoff: true });
    expect(server.calls).toEqual([]);
    expect((await allThrows(db)).map((r) => r.status)).toEqual(["draft"]);
    await queue.enqueue(sample("d", 1));
    await queue.flush();
    expect(server.calls).toEqual(["d"]);
    expect((await allThrows(db)).map((r) => [r.id, r.status, r.athlete_id])).toEqual([["d", "uploaded", 7]]);
  });

  it("concurrent flushes do not upload a throw twice", async () => {
    const server = new FakeServer();
    const queue = new UploadQueue(db, server.upload, new ManualClock());
    await queue.enqueue(sample("a", 1));
    await Promise.all([queue.flush(), queue.flush(), queue.flush()]);
    expect(server.calls.filter((id) => id === "a")).toHaveLength(1);
  });

  it("a throw deleted while its upload is under way is not written back by the outcome", async () => {
    let release!: () => void;
    const gate = new Promise<void>((r) => (release = r));
    const upload = async (): Promise<UploadOutcome> => {
      await gate;
      throw new TypeError("Failed to fetch"); // a retry outcome: the pass writes attempts back
    };
    const queue = new UploadQueue(db, upload, new ManualClock());
    await queue.enqueue(sample("a", 1)); // its pass starts and waits in the upload
    await deleteThrow(db, "a");
    release();
    await queue.flush();
    expect(await allThrows(db)).toEqual([]);
  });

  it("an exclusive section's error goes to its caller, and a pass asked for during it runs after it", async () => {
    const server = new FakeServer();
    const queue = new UploadQueue(db, server.upload, new ManualClock());
    await queue.enqueue(sample("a", 1));
    await queue.flush();
    const order: string[] = [];
    const failing = queue.exclusive(async () => {
      order.push("section");
      await queue.enqueue(sample("b", 2)); // its flush waits for the section
      await new Promise((r) => setTimeout(r, 20)); // time enough for a pass that did not wait
      order.push(`calls during the section: ${server.calls.join(",")}`);
      throw new Error("the server refused the delete: 404");
    });
    await expect(failing).rejects.toThrow("the server refused the delete: 404");
    await queue.flush();
    expect(order).toEqual(["section", "calls during the section: a"]);
    expect(server.calls).toEqual(["a", "b"]);
  });

  it("a rejected throw is kept with the server's message and not retried", async () => {
    const queue = new UploadQueue(db, async () => ({ kind: "rejected", message: "crc_mismatch at byte 812" }), new ManualClock());
    await queue.enqueue(sample("a", 1));
    await queue.flush({ ignoreBackoff: true });
    const [row] = await allThrows(db);
    expect(row?.status).toBe("rejected");
    expect(row?.last_error).toBe("crc_mismatch at byte 812");
    expect(queue.getState()).toMatchObject({ pending: 0, rejected: 1 });
  });

  it("waits for a login instead of retrying when unauthorized", async () => {
    let authorized = false;
    const server = new FakeServer();
    const upload = async (r: StoredThrow): Promise<UploadOutcome> =>
      authorized ? server.upload(r) : { kind: "unauthorized", message: "Not authenticated" };
    const clock = new ManualClock();
    const queue = new UploadQueue(db, upload, clock);
    await queue.enqueue(sample("a", 1));
    await queue.flush();
    expect(queue.getState()).toMatchObject({ pending: 1, needsLogin: true });
    expect(clock.timers).toHaveLength(0);
    authorized = true;
    await queue.loggedIn();
    expect(queue.getState()).toMatchObject({ pending: 0, needsLogin: false });
  });

  it("uploads oldest first and stops at the first network failure", async () => {
    const server = new FakeServer();
    const order: string[] = [];
    let failAt = "b";
    const upload = async (r: StoredThrow): Promise<UploadOutcome> => {
      order.push(r.id);
      if (r.id === failAt) return { kind: "retry", message: "HTTP 503" };
      return server.upload(r);
    };
    const clock = new ManualClock();
    const queue = new UploadQueue(db, upload, clock);
    server.up = true;
    await queue.enqueue(sample("c", 3));
    await queue.enqueue(sample("a", 1));
    await queue.enqueue(sample("b", 2));
    await new Promise((r) => setTimeout(r, 0));
    await queue.flush();
    expect(order.filter((id) => id === "c")).toHaveLength(1);
    expect(queue.getState().pending).toBe(1);
    // the scheduled retry fires after the backoff and succeeds
    failAt = "none";
    expect(clock.timers).toHaveLength(1);
    clock.advance(2_000);
    await queue.flush();
    expect(queue.getState().pending).toBe(0);
    expect([...server.stored.keys()].sort()).toEqual(["a", "b", "c"]);
  });
});

describe("backoffDelay_ms", () => {
  it("doubles per attempt up to the cap, within ±20 %", () => {
    const d1 = backoffDelay_ms(1, "x", 1000, 60_000);
    const d3 = backoffDelay_ms(3, "x", 1000, 60_000);
    expect(d1).toBeGreaterThanOrEqual(800);
    expect(d1).toBeLessThanOrEqual(1200);
    expect(d3 / d1).toBeCloseTo(4, 5);
    expect(backoffDelay_ms(20, "x", 1000, 60_000)).toBeLessThanOrEqual(72_000);
  });
});

describe("UploadQueue when the account changes (issue 24, row 2)", () => {
  const coach = { id: 1, email: "coach@club.example" };
  const other = { id: 2, email: "someone@else.example" };

  it("holds a field throw saved under another login and asks, instead of sending or dropping it", async () => {
    const server = new FakeServer();
    let me: typeof coach | null = coach;
    const queue = new UploadQueue(db, server.upload, { ...new ManualClock(), account: () => me });
    server.up = false;
    await queue.enqueue(sample("field", 1)); // saved at the field, offline, as the coach
    await queue.flush();
    server.up = true;
    me = other; // the browser is now logged in to another account (e.g. a forced login)
    await queue.loggedIn();
    expect(server.calls.filter((id) => id === "field")).toHaveLength(1); // only the offline try
    expect(server.stored.size).toBe(0);
    const [row] = await allThrows(db);
    expect(row?.status).toBe("held");
    expect(row?.last_error).toBe("saved while logged in as coach@club.example");
    expect(queue.getState()).toMatchObject({ held: 1, heldFor: ["coach@club.example"], rejected: 0, pending: 0 });

    // the user says: keep it for the coach; the coach logs in again and it goes
    await queue.releaseHeld();
    me = coach;
    await queue.loggedIn();
    expect(server.stored.has("field")).toBe(true);
    expect((await allThrows(db))[0]?.status).toBe("uploaded");
  });

  it("a throw kept for its login goes when that login is back, even if a pass under the other login held it again", async () => {
    const server = new FakeServer();
    let me: typeof coach | null = coach;
    const queue = new UploadQueue(db, server.upload, { ...new ManualClock(), account: () => me });
    server.up = false;
    await queue.enqueue(sample("kept", 1));
    await queue.flush();
    server.up = true;
    me = other;
    await queue.flush({ ignoreBackoff: true });
    await queue.releaseHeld(); // "keep it for the coach"
    await queue.flush({ ignoreBackoff: true }); // a pass while the other login is still in: held again
    expect((await allThrows(db))[0]?.status).toBe("held");
    me = coach;
    await queue.loggedIn();
    expect(server.stored.has("kept")).toBe(true);
    expect((await allThrows(db))[0]?.status).toBe("uploaded");
  });

  it("sends held throws to the account the user picks", async () => {
    const server = new FakeServer();
    let me: typeof coach | null = coach;
    const queue = new UploadQueue(db, server.upload, { ...new ManualClock(), account: () => me });
    server.up = false;
    await queue.enqueue(sample("a", 1));
    await queue.flush();
    server.up = true;
    me = other;
    await queue.flush({ ignoreBackoff: true });
    expect(queue.getState().held).toBe(1);
    await queue.sendHeldTo(other);
    const [row] = await allThrows(db);
    expect([row?.status, row?.account_email]).toEqual(["uploaded", "someone@else.example"]);
    expect(queue.getState()).toMatchObject({ held: 0, heldFor: [] });
  });

  it("a 404 for an athlete this login cannot see holds the throw; it is never marked refused", async () => {
    const answers: UploadOutcome[] = [{ kind: "other_account", message: "this login cannot send it (404): Athlete not found" }];
    const server = new FakeServer();
    const upload = async (r: StoredThrow): Promise<UploadOutcome> => answers.shift() ?? server.upload(r);
    const queue = new UploadQueue(db, upload, { ...new ManualClock(), account: () => coach });
    await queue.enqueue(sample("a", 1));
    await queue.flush({ ignoreBackoff: true });
    expect((await allThrows(db))[0]?.status).toBe("held");
    expect(queue.getState()).toMatchObject({ held: 1, rejected: 0 });
    await queue.sendHeldTo(coach);
    expect(server.stored.has("a")).toBe(true);
  });
});

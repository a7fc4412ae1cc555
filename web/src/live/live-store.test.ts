// Where live throws go: the phone's database and the upload queue, then the server's copy when
// the coach moves or deletes one that is already uploaded (also while its upload is under way).
import "fake-indexeddb/auto";
import { beforeEach, describe, expect, it } from "vitest";
import { getThrow, openThrowDb, type StoredThrow, type ThrowDb } from "../storage/throw-db";
import { UploadQueue, type UploadOutcome } from "../storage/upload-queue";
import type { LiveThrow } from "./live-session";
import type { api } from "../api/client";
import { neverAnswered } from "../api/test-support";
import { apiServer, liveStore, type LiveServer } from "./live-store";

/** Stores each UUID once, like the real server; `gate` holds an upload until released. */
class FakeServer implements LiveServer {
  throws = new Map<string, { athlete_id: number }>();
  uploads: string[] = [];
  up = true;
  gate: Promise<void> | null = null;
  upload = async (record: StoredThrow): Promise<UploadOutcome> => {
    this.uploads.push(record.id);
    if (!this.up) throw new TypeError("Failed to fetch");
    if (this.gate) await this.gate;
    if (!this.throws.has(record.id)) this.throws.set(record.id, { athlete_id: record.athlete_id });
    return { kind: "stored", server_throw_id: record.id };
  };
  async moveThrow(id: string, athlete_id: number): Promise<void> {
    const t = this.throws.get(id);
    if (!t) throw new Error(`404 Throw not found: ${id}`);
    t.athlete_id = athlete_id;
  }
  async deleteThrow(id: string): Promise<void> {
    if (!this.throws.delete(id)) throw new Error(`404 Throw not found: ${id}`);
  }
}

let n = 0;
let db: ThrowDb;
let server: FakeServer;
let queue: UploadQueue;
let store: ReturnType<typeof liveStore>;

const entry = (id: string, athlete_id = 1): LiveThrow => ({ id, wristband_id: "band", athlete_id, athlete_name: `athlete ${athlete_id}`, capture_id: 5, received_ms: 1000, device_peak_speed_mps: 20, device_peak_low_mps: null, device_peak_high_mps: null, detected: null, release_unix_ms: null, waiting: false, deleting: false });
const LOG = new Uint8Array([1, 2, 3]);

beforeEach(async () => {
  db = await openThrowDb(`live-store-${n++}`);
  server = new FakeServer();
  queue = new UploadQueue(db, server.upload, { base_delay_ms: 1, max_delay_ms: 1 });
  store = liveStore({ db, queue, implement_kg: () => 1.75, server });
});

describe("liveStore", () => {
  it("stores a pulled throw pending with its athlete and implement, and uploads it without a tap", async () => {
    await store.store(entry("t1", 4), LOG);
    await queue.flush();
    expect(server.throws.get("t1")).toEqual({ athlete_id: 4 });
    expect(await getThrow(db, "t1")).toMatchObject({ status: "uploaded", athlete_id: 4, implement_kg: 1.75, capture_log: LOG });
  });

  it("stores the same capture once when the wristband sends it again", async () => {
    await store.store(entry("t1"), LOG);
    await queue.flush();
    await store.store(entry("t1"), LOG);
    await queue.flush();
    expect(server.uploads).toEqual(["t1"]);
    expect(await getThrow(db, "t1")).toMatchObject({ status: "uploaded" });
  });

  it("moves a throw not yet uploaded on the phone: it uploads under the new athlete", async () => {
    server.up = false;
    await store.store(entry("t1", 1), LOG);
    await store.reassign(entry("t1", 1), { athlete_id: 2, athlete_name: "Ben" });
    expect(await getThrow(db, "t1")).toMatchObject({ status: "pending", athlete_id: 2, athlete_name: "Ben" });
    server.up = true;
    await queue.flush({ ignoreBackoff: true });
    expect(server.throws.get("t1")).toEqual({ athlete_id: 2 });
  });

  it("moves an uploaded throw on the server, also when the move comes during its upload", async () => {
    let release!: () => void;
    server.gate = new Promise((r) => (release = r));
    await store.store(entry("t1", 1), LOG); // the upload starts and waits at the gate
    const moving = store.reassign(entry("t1", 1), { athlete_id: 2, athlete_name: "Ben" });
    await new Promise((r) => setTimeout(r, 20));
    release();
    await moving;
    expect(server.throws.get("t1")).toEqual({ athlete_id: 2 });
    expect(await getThrow(db, "t1")).toMatchObject({ status: "uploaded", athlete_id: 2 });
  });

  it("deletes a throw not yet uploaded before it ever reaches the server", async () => {
    server.up = false;
    await store.store(entry("t1"), LOG);
    await store.remove(entry("t1"));
    server.up = true;
    await queue.flush({ ignoreBackoff: true });
    expect(await getThrow(db, "t1")).toBeUndefined();
    expect(server.throws.has("t1")).toBe(false);
  });

  it("deletes an uploaded throw on the server and on the phone, also when the delete comes during its upload", async () => {
    let release!: () => void;
    server.gate = new Promise((r) => (release = r));
    await store.store(entry("t1"), LOG);
    const removing = store.remove(entry("t1"));
    await new Promise((r) => setTimeout(r, 20));
    release();
    await removing;
    expect(server.throws.has("t1")).toBe(false);
    expect(await getThrow(db, "t1")).toBeUndefined();
  });

  /** t1 failed its first upload and waits out a long backoff; the server is back, and the next
   * upload (asked for while the coach's change is being made) waits at the gate. */
  async function aRetryStartsDuringTheChange(change: (s: ReturnType<typeof liveStore>) => Promise<void>): Promise<void> {
    queue = new UploadQueue(db, server.upload, { base_delay_ms: 60_000, max_delay_ms: 60_000 });
    const slow = liveStore({ db, queue, implement_kg: () => 1.75, server });
    server.up = false;
    await slow.store(entry("t1", 1), LOG);
    await queue.flush();
    server.up = true;
    let release!: () => void;
    server.gate = new Promise((r) => (release = r));
    const changing = change(slow);
    const retry = queue.flush({ ignoreBackoff: true }); // e.g. the wristband's next throw arriving
    await new Promise((r) => setTimeout(r, 20));
    release();
    await changing;
    await retry;
    await queue.flush({ ignoreBackoff: true });
  }

  it("a delete never leaves the server a copy, also when an upload starts while it is being made", async () => {
    await aRetryStartsDuringTheChange((s) => s.remove(entry("t1")));
    expect(await getThrow(db, "t1")).toBeUndefined();
    expect(server.throws.has("t1")).toBe(false); // before: the upload began after the read and landed after the delete
  });

  it("a move is never undone by an upload that starts while it is being made", async () => {
    await aRetryStartsDuringTheChange((s) => s.reassign(entry("t1", 1), { athlete_id: 2, athlete_name: "Ben" }));
    expect(server.throws.get("t1")).toEqual({ athlete_id: 2 }); // before: the old athlete, sent by the upload
    expect(await getThrow(db, "t1")).toMatchObject({ status: "uploaded", athlete_id: 2 });
  });

  it("a server call made while the queue is held gives up instead of hanging the uploads", async () => {
    // A half-open connection: the request is never answered; only its signal can end it. The stub
    // is the client (uploader.test.ts says why not a fetch behind openapi-fetch).
    const never = (_: string, init: { signal?: AbortSignal }) => neverAnswered(init.signal);
    const live = apiServer({ PATCH: never, DELETE: never } as unknown as typeof api, 50);
    await expect(live.deleteThrow("t1")).rejects.toThrow(/timed? ?out/i);
    await expect(live.moveThrow("t1", 2)).rejects.toThrow(/timed? ?out/i);
  });
});

import { createServer, type Socket } from "node:net";
import createClient from "openapi-fetch";
import { describe, expect, it } from "vitest";
import type { api } from "../api/client";
import { neverAnswered } from "../api/test-support";
import type { paths } from "../api/schema";
import type { StoredThrow } from "./throw-db";
import { uploadTimeout_ms } from "../api/timeout";
import { outcomeFor, throwUploader, toBase64 } from "./uploader";

describe("outcomeFor", () => {
  it("stored on 201 (new) and 200 (the same UUID again)", () => {
    expect(outcomeFor(201, {}, "u1")).toEqual({ kind: "stored", server_throw_id: "u1" });
    expect(outcomeFor(200, {}, "u1")).toEqual({ kind: "stored", server_throw_id: "u1" });
  });
  it("a corrupt log is rejected with the codec's code and offset, not retried", () => {
    expect(outcomeFor(422, { detail: "Capture log rejected", code: "crc_mismatch", offset: 812 }, null)).toEqual({
      kind: "rejected",
      message: "Capture log rejected (crc_mismatch at byte 812)",
    });
  });
  it("waits for a login on 401 and retries on 429 and 5xx", () => {
    expect(outcomeFor(401, { detail: "Not authenticated" }, null)).toEqual({ kind: "unauthorized", message: "Not authenticated" });
    expect(outcomeFor(503, { detail: "Service unavailable" }, null).kind).toBe("retry");
    expect(outcomeFor(429, { detail: "slow down" }, null).kind).toBe("retry");
  });
  it("an athlete this login cannot see holds the throw for a choice of account, never refuses it", () => {
    expect(outcomeFor(404, { detail: "Athlete not found" }, null)).toEqual({ kind: "other_account", message: "this login cannot send it (404): Athlete not found" });
    expect(outcomeFor(403, { detail: "Not your athlete" }, null).kind).toBe("other_account");
  });
  it("other refusals say what the server said", () => {
    expect(outcomeFor(409, { detail: "Throw id is already used by a different capture" }, null)).toEqual({
      kind: "rejected", message: "server refused the throw (409): Throw id is already used by a different capture" });
  });
});

it("toBase64 matches Node's encoder, also past the 32 KB chunk size", () => {
  const bytes = Uint8Array.from({ length: 100_003 }, (_, i) => (i * 7919) & 0xff);
  expect(toBase64(bytes)).toBe(Buffer.from(bytes).toString("base64"));
});

describe("throwUploader", () => {
  const record = {
    id: "7d4f0e3c-1b2a-4c5d-8e9f-0a1b2c3d4e5f", athlete_id: 3, session_id: null, implement_kg: 2, measured_distance_m: null,
    notes: "", capture_log: new Uint8Array([1, 2, 3]), created_ms: 0, device_peak_speed_mps: null, athlete_name: "Ana",
    status: "pending", attempts: 0, next_attempt_ms: 0, last_error: null, server_throw_id: null,
  } as StoredThrow;

  it("an upload on a connection that never answers gives up and is retried, not waited on for ever", async () => {
    // A half-open connection: only the call's signal can end it (without one this test hangs). The
    // stub is the client itself, listening on the signal the code passes: Node's Request follows
    // that signal through a weak reference to its own controller, which the collector may take.
    const hanging = { POST: (_: string, init: { signal?: AbortSignal }) => neverAnswered(init.signal) } as unknown as typeof api;
    const upload = throwUploader(hanging, () => 50, () => true);
    const outcome = await upload(record);
    expect(outcome.kind).toBe("retry");
    expect(outcome.kind === "retry" && outcome.message).toMatch(/timed? ?out/i);
  });

  it("the same over a real socket: a loopback server that accepts and never answers", async () => {
    // Node's own fetch on a half-open connection, not a stub: the upload still ends in a retry.
    const sockets: Socket[] = [];
    const server = createServer((socket) => { sockets.push(socket); });
    await new Promise<void>((resolve) => server.listen(0, "127.0.0.1", resolve));
    const { port } = server.address() as { port: number };
    try {
      const upload = throwUploader(createClient<paths>({ baseUrl: `http://127.0.0.1:${port}` }), () => 200, () => true);
      const outcome = await upload(record);
      expect(outcome.kind).toBe("retry");
      expect(outcome.kind === "retry" && outcome.message).toMatch(/timed? ?out/i);
      expect(sockets.length).toBe(1); // the request did reach the server
    } finally {
      sockets.forEach((socket) => socket.destroy());
      await new Promise((resolve) => server.close(resolve));
    }
  });

  it("sends the throw with its UUID and the log in base64, and reads the stored id", async () => {
    const seen: unknown[] = [];
    const answer = async (request: Request): Promise<Response> => {
      seen.push(await request.json());
      return new Response(JSON.stringify({ id: record.id }), { status: 201, headers: { "content-type": "application/json" } });
    };
    const upload = throwUploader(createClient<paths>({ baseUrl: "http://127.0.0.1:9", fetch: answer }), () => 5_000, () => true);
    expect(await upload(record)).toEqual({ kind: "stored", server_throw_id: record.id });
    expect(seen).toEqual([expect.objectContaining({ id: record.id, athlete_id: 3, capture_log_b64: "AQID" })]);
  });

  it("waits for a login without sending anything", async () => {
    const never = (): Promise<Response> => { throw new Error("sent without a session"); };
    const upload = throwUploader(createClient<paths>({ baseUrl: "http://127.0.0.1:9", fetch: never }), () => 50, () => false);
    expect(await upload(record)).toEqual({ kind: "unauthorized", message: "log in to upload" });
  });

  it("the time-out grows with the log: 30 s, plus 10 s per 100 kB", () => {
    expect(uploadTimeout_ms(0)).toBe(30_000);
    expect(uploadTimeout_ms(100_000)).toBe(40_000);
  });
});

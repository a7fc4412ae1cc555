import "fake-indexeddb/auto";
import { describe, expect, it } from "vitest";
import { getClip, openClipDb, saveClip } from "../storage/clip-db";
import { getThrow, openThrowDb, putThrow, saveDraft } from "../storage/throw-db";
import { clipOutcomeFor, ClipUploader, sendClip, type ClipOutcome } from "./clip-uploader";
import type { StoredClip } from "../storage/clip-db";

let n = 0;
const roomy = async () => ({ quota: 1e12, usage: 0 });

async function setup() {
  const clips = await openClipDb(`clip-up-${n}`);
  const throws = await openThrowDb(`throws-up-${n++}`);
  const sent: string[] = [];
  let answer: ClipOutcome = { kind: "stored" };
  const uploader = new ClipUploader(clips, throws, async (c) => (sent.push(c.id), answer));
  const addClip = (id: string) => saveClip(clips, { id, created_ms: 1, bytes: new Uint8Array(10), content_type: "video/mp4", offset_s: 0, duration_s: 1, width: 1, height: 1, frame_rate_hz: 30, sync_method: "set_time" }, roomy);
  const addThrow = async (id: string, status: "draft" | "uploaded") => {
    await saveDraft(throws, { id, created_ms: 1, capture_log: new Uint8Array(1), device_peak_speed_mps: null });
    if (status === "uploaded") await putThrow(throws, { ...(await getThrow(throws, id))!, status: "uploaded" });
  };
  return { clips, throws, sent, uploader, addClip, addThrow, answer: (a: ClipOutcome) => (answer = a) };
}

describe("ClipUploader", () => {
  it("waits for the throw to be on the server, then sends the clip once and drops it here", async () => {
    const s = await setup();
    await s.addThrow("a", "draft");
    await s.addClip("a");
    await s.uploader.flush();
    expect(s.sent).toEqual([]);
    await putThrow(s.throws, { ...(await getThrow(s.throws, "a"))!, status: "uploaded" });
    await s.uploader.flush();
    expect(s.sent).toEqual(["a"]);
    expect(await getClip(s.clips, "a")).toBeUndefined();
    await s.uploader.flush();
    expect(s.sent).toEqual(["a"]);
  });
  it("keeps the clip for a retry while the server is unreachable", async () => {
    const s = await setup();
    await s.addThrow("b", "uploaded");
    await s.addClip("b");
    s.answer({ kind: "retry", message: "server not reachable" });
    await s.uploader.flush();
    const kept = await getClip(s.clips, "b");
    expect(kept?.attempts).toBe(1);
    expect(kept?.last_error).toBe("server not reachable");
  });
  it("drops the clip of a capture discarded on the phone", async () => {
    const s = await setup();
    await s.addClip("c");
    await s.uploader.flush();
    expect(s.sent).toEqual([]);
    expect(await getClip(s.clips, "c")).toBeUndefined();
  });
});

describe("clipOutcomeFor", () => {
  it("maps the server's answers", () => {
    expect(clipOutcomeFor(201, {})).toEqual({ kind: "stored" });
    expect(clipOutcomeFor(200, {})).toEqual({ kind: "stored" });
    expect(clipOutcomeFor(404, { detail: "Throw not found" })).toEqual({ kind: "gone", message: "Throw not found" });
    expect(clipOutcomeFor(503, { detail: "down" }).kind).toBe("retry");
    expect(clipOutcomeFor(413, { detail: "Video too large: the limit is 4096 bytes, got 5000", code: "video_too_large" })).toEqual({
      kind: "rejected", message: "server refused the video (413): Video too large: the limit is 4096 bytes, got 5000 (video_too_large)",
    });
  });
});

describe("sendClip on a connection that stops answering", () => {
  const clip = { id: "7d4f0e3c-1b2a-4c5d-8e9f-0a1b2c3d4e5f", offset_s: 0, duration_s: 4, width: 640, height: 480,
    frame_rate_hz: 30, sync_method: "motion", content_type: "video/webm", bytes: new Uint8Array([1, 2, 3]) } as unknown as StoredClip;
  // As fetch does: the request, and the answer's body, end with an error when the signal aborts.
  const aborted = (signal: AbortSignal | null | undefined) =>
    new Promise<never>((_, reject) => signal?.addEventListener("abort", () => reject(signal.reason as Error)));

  it("no answer at all: gives up and is retried", async () => {
    const hanging = ((_: RequestInfo | URL, init?: RequestInit) => aborted(init?.signal)) as typeof fetch;
    const outcome = await sendClip(clip, hanging, () => true, () => 50);
    expect(outcome.kind).toBe("retry");
    expect(outcome.kind === "retry" && outcome.message).toMatch(/timed? ?out/i);
  });

  it("an answer whose body never arrives: gives up too, not read as an empty body", async () => {
    const stalled = (async (_: RequestInfo | URL, init?: RequestInit) => {
      const body = new ReadableStream({ start(controller) { aborted(init?.signal).catch((e: unknown) => controller.error(e)); } });
      return new Response(body, { status: 201, headers: { "content-type": "application/json" } });
    }) as typeof fetch;
    const outcome = await sendClip(clip, stalled, () => true, () => 50);
    expect(outcome.kind).toBe("retry");
  });

  it("a prompt answer is read as before", async () => {
    const answer = (async () => new Response(JSON.stringify({ id: 1 }), { status: 201 })) as typeof fetch;
    expect(await sendClip(clip, answer, () => true, () => 5_000)).toEqual(clipOutcomeFor(201, { id: 1 }));
  });
});

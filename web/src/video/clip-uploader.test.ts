import "fake-indexeddb/auto";
import { describe, expect, it } from "vitest";
import { getClip, openClipDb, saveClip } from "../storage/clip-db";
import { getThrow, openThrowDb, putThrow, saveDraft } from "../storage/throw-db";
import { clipOutcomeFor, ClipUploader, type ClipOutcome } from "./clip-uploader";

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

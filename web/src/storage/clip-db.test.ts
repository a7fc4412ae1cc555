import "fake-indexeddb/auto";
import { describe, expect, it } from "vitest";
import { checkQuota, getClip, openClipDb, QUOTA_RESERVE_BYTES, saveClip, StorageFullError } from "./clip-db";

const MB = 1024 * 1024;
let n = 0;

function clip(id: string, bytes: number) {
  return {
    id, created_ms: 1, bytes: new Uint8Array(bytes), content_type: "video/webm" as const, offset_s: -1.5, duration_s: 6,
    width: 1280, height: 720, frame_rate_hz: 30, sync_method: "set_time" as const,
  };
}

describe("checkQuota", () => {
  it("refuses a clip that leaves less than the reserve, naming both sizes", () => {
    const estimate = { quota: 100 * MB, usage: 100 * MB - QUOTA_RESERVE_BYTES - 2 * MB };
    expect(() => checkQuota(estimate, 3 * MB)).toThrow(StorageFullError);
    expect(() => checkQuota(estimate, 3 * MB)).toThrow("the clip needs 3.0 MB and 2.0 MB is free");
    expect(() => checkQuota(estimate, 1 * MB)).not.toThrow();
  });
  it("lets the write try when the browser cannot tell", () => {
    expect(() => checkQuota({}, 50 * MB)).not.toThrow();
  });
});

describe("saveClip", () => {
  it("keeps a clip waiting for its throw", async () => {
    const db = await openClipDb(`clips-test-${n++}`);
    await saveClip(db, clip("t1", 1000), async () => ({ quota: 1e12, usage: 0 }));
    const got = await getClip(db, "t1");
    expect(got?.status).toBe("waiting");
    expect(got?.bytes.byteLength).toBe(1000);
    expect(got?.offset_s).toBe(-1.5);
  });
  it("stores nothing when the phone is full", async () => {
    const db = await openClipDb(`clips-test-${n++}`);
    await expect(saveClip(db, clip("t2", 5 * MB), async () => ({ quota: 30 * MB, usage: 10 * MB }))).rejects.toThrow("storage for the app is full");
    expect(await getClip(db, "t2")).toBeUndefined();
  });
});

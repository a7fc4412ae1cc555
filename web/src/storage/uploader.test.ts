import { describe, expect, it } from "vitest";
import { outcomeFor, toBase64 } from "./uploader";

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

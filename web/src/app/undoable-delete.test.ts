import { describe, expect, it } from "vitest";
import { PendingDelete } from "./undoable-delete";

const wait = (ms: number) => new Promise((r) => setTimeout(r, ms));

describe("PendingDelete", () => {
  it("sends the delete once the undo window has passed", async () => {
    let sent = 0;
    const d = new PendingDelete(async () => void sent++, 30);
    await wait(10);
    expect(sent).toBe(0);
    expect(await d.outcome).toBe("deleted");
    expect(sent).toBe(1);
  });
  it("Undo within the window: nothing is ever sent", async () => {
    let sent = 0;
    const d = new PendingDelete(async () => void sent++, 30);
    expect(d.undo()).toBe(true);
    expect(await d.outcome).toBe("undone");
    await wait(50);
    expect(sent).toBe(0);
    await d.flush(); // leaving the page after an undo sends nothing either
    expect(sent).toBe(0);
  });
  it("leaving the page sends it at once, and only once; a late Undo is refused", async () => {
    let sent = 0;
    const d = new PendingDelete(async () => void sent++, 10_000);
    await d.flush();
    expect(await d.outcome).toBe("deleted");
    expect(d.undo()).toBe(false);
    await d.flush();
    expect(sent).toBe(1);
  });
  it("a failed delete is reported, not swallowed", async () => {
    const d = new PendingDelete(async () => {
      throw new Error("HTTP 503");
    }, 5);
    await expect(d.outcome).rejects.toThrow("HTTP 503");
  });
});

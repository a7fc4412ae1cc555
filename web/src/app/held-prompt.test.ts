// @vitest-environment happy-dom
import { describe, expect, it } from "vitest";
import { heldWords, mountHeldPrompt, type HeldQueue } from "./held-prompt";

function fakeQueue(held: number, heldFor: string[]) {
  const listeners: ((s: { held: number; heldFor: string[] }) => void)[] = [];
  const calls: string[] = [];
  const state = { held, heldFor };
  const queue: HeldQueue = {
    getState: () => state,
    subscribe: (l) => listeners.push(l),
    sendHeldTo: async (a) => void calls.push(`send ${a.email}`),
    releaseHeld: async () => void calls.push("keep"),
  };
  return { queue, calls, emit: () => listeners.forEach((l) => l(state)) };
}

describe("the held-throws prompt", () => {
  it("names both logins on its buttons", () => {
    const w = heldWords(2, ["coach@club.example"], "ana@club.example");
    expect(w.title).toBe("Where should these 2 throws go?");
    expect(w.send).toBe("Send to ana@club.example");
    expect(w.keep).toBe("Keep for coach@club.example");
    expect(w.body).toContain("saved on this phone while logged in as coach@club.example");
  });

  it("opens by itself when throws are held, sends them to the login in use, and closes", () => {
    const host = document.createElement("div");
    const { queue, calls, emit } = fakeQueue(1, ["coach@club.example"]);
    mountHeldPrompt(host, queue, () => ({ id: 7, email: "ana@club.example" }));
    const box = host.querySelector<HTMLElement>("[data-role=held-prompt]")!;
    expect(box.hidden).toBe(true);
    emit();
    expect(box.hidden).toBe(false);
    host.querySelector<HTMLButtonElement>("[data-role=held-send]")!.click();
    expect(calls).toEqual(["send ana@club.example"]);
    expect(box.hidden).toBe(true);
    expect(host.querySelector("[data-role=held-result]")!.textContent).toBe("1 throw sent to ana@club.example.");
  });

  it("keeps them for their login and does not ask again by itself; the badge reopens it", () => {
    const host = document.createElement("div");
    const { queue, calls, emit } = fakeQueue(2, ["coach@club.example"]);
    const prompt = mountHeldPrompt(host, queue, () => ({ id: 7, email: "ana@club.example" }));
    emit();
    host.querySelector<HTMLButtonElement>("[data-role=held-keep]")!.click();
    expect(calls).toEqual(["keep"]);
    const box = host.querySelector<HTMLElement>("[data-role=held-prompt]")!;
    emit(); // held again by the next upload pass
    expect(box.hidden).toBe(true);
    prompt.open();
    expect(box.hidden).toBe(false);
  });
});

describe("the held-throws prompt's room", () => {
  it("takes none while there is nothing to ask", () => {
    const host = document.createElement("div");
    const { queue, emit } = fakeQueue(0, []);
    mountHeldPrompt(host, queue, () => ({ id: 7, email: "ana@club.example" }));
    emit();
    expect(host.hidden).toBe(true);
  });
});

// Issue 24 row 2: throws saved under another login are held, and the app asks in the page where
// they go (a bare window.confirm() had "OK/Cancel" for two different logins, no names on the
// buttons, and could not be reached again once dismissed). The prompt opens by itself when
// throws are held for someone else, and again from the queue badge.
import { escapeHtml } from "./dom";

export interface HeldQueue {
  getState(): { held: number; heldFor: string[] };
  subscribe(listener: (state: { held: number; heldFor: string[] }) => void): unknown;
  sendHeldTo(account: { id: number; email: string }): Promise<void>;
  releaseHeld(): Promise<void>;
}

export interface HeldWords { title: string; body: string; send: string; keep: string }

export function heldWords(held: number, heldFor: readonly string[], to: string): HeldWords {
  const them = held === 1 ? "it" : "them";
  const owners = heldFor.join(", ");
  return {
    title: held === 1 ? "Where should this throw go?" : `Where should these ${held} throws go?`,
    body: `${held} ${held === 1 ? "throw was" : "throws were"} saved on this phone while logged in as ${owners}. You are logged in as ${to} now. Send ${them} to ${to}, or keep ${them} for ${owners} (${them === "it" ? "it is" : "they are"} sent when that login is back).`,
    send: `Send to ${to}`,
    keep: `Keep for ${owners}`,
  };
}

export const HELD_PROMPT_HTML = `
  <section class="card held-prompt" data-role="held-prompt" role="alertdialog" aria-labelledby="held-title" aria-describedby="held-body" hidden>
    <h2 id="held-title" data-role="held-title"></h2>
    <p id="held-body" data-role="held-body"></p>
    <div class="row">
      <button type="button" data-role="held-send"></button>
      <button type="button" class="secondary" data-role="held-keep"></button>
    </div>
  </section>
  <p class="muted held-result" data-role="held-result" role="status"></p>`;

/** Mounts the prompt in `host`; `user()` is the login now in use. Returns `open` for the badge. */
export function mountHeldPrompt(host: HTMLElement, queue: HeldQueue, user: () => { id: number; email: string } | null): { open(): void } {
  host.insertAdjacentHTML("afterbegin", HELD_PROMPT_HTML);
  const box = host.querySelector<HTMLElement>("[data-role=held-prompt]")!;
  const result = host.querySelector<HTMLElement>("[data-role=held-result]")!;
  const send = box.querySelector<HTMLButtonElement>("[data-role=held-send]")!;
  const keep = box.querySelector<HTMLButtonElement>("[data-role=held-keep]")!;
  // "Keep" puts them back to wait, and the next upload pass holds them again: not asked again
  // by itself for the same login (the badge still opens it).
  let dismissedFor: number | null = null;
  // the host takes no room while there is nothing to ask or say (the field screen's first screen)
  const sync = () => (host.hidden = box.hidden && result.textContent === "");
  sync();
  const show = (focus: boolean) => {
    const { held, heldFor } = queue.getState();
    const me = user();
    if (held === 0 || !me) {
      box.hidden = true;
      sync();
      return;
    }
    const words = heldWords(held, heldFor, me.email);
    box.querySelector("[data-role=held-title]")!.textContent = words.title;
    box.querySelector("[data-role=held-body]")!.textContent = words.body;
    send.textContent = words.send;
    keep.textContent = words.keep;
    box.hidden = false;
    // Opened by itself it does not take the focus from the page being drawn (the router moves
    // it to the page's heading); from the badge it does.
    sync();
    if (focus) send.focus();
  };
  const answered = (text: string) => {
    box.hidden = true;
    result.innerHTML = escapeHtml(text);
    sync();
  };
  send.addEventListener("click", () => {
    const me = user();
    if (!me) return;
    const { held } = queue.getState();
    answered(`${held} ${held === 1 ? "throw" : "throws"} sent to ${me.email}.`);
    void queue.sendHeldTo(me);
  });
  keep.addEventListener("click", () => {
    const { held, heldFor } = queue.getState();
    dismissedFor = user()?.id ?? null;
    answered(`${held} ${held === 1 ? "throw" : "throws"} kept for ${heldFor.join(", ")}: sent when that login is back.`);
    void queue.releaseHeld();
  });
  queue.subscribe((state) => {
    if (state.held === 0) {
      box.hidden = true;
      sync();
    } else if (dismissedFor === null || dismissedFor !== user()?.id) show(false);
  });
  return { open: () => show(true) };
}

// "On this phone": the throws in IndexedDB and where each one is (draft, waiting, uploaded,
// refused), so a coach can see that nothing was lost.
import { escapeHtml, fmt } from "../app/dom";
import type { StoredThrow } from "../storage/throw-db";

const STATE_WORDS: Record<StoredThrow["status"], string> = {
  draft: "on this phone only",
  pending: "waiting to upload",
  uploaded: "uploaded",
  rejected: "refused by the server",
  held: "saved under another login: choose where to send",
};

export interface LocalThrowActions {
  open(id: string): void;
  discard(id: string): void;
}

export function renderLocalThrows(list: HTMLElement, rows: readonly StoredThrow[], actions: LocalThrowActions): void {
  list.replaceChildren(
    ...rows.map((r) => {
      const li = document.createElement("li");
      li.dataset.status = r.status;
      li.dataset.id = r.id;
      const when = new Date(r.created_ms).toLocaleTimeString();
      const what = r.status === "draft" ? "not saved yet" : `${escapeHtml(r.athlete_name)} · ${r.implement_kg} kg`;
      li.innerHTML =
        `<span>${when} · ${what} · device peak ${fmt(r.device_peak_speed_mps, 2, "m/s")}</span> <strong class="badge ${r.status}">${STATE_WORDS[r.status]}</strong>` +
        (r.last_error && r.status !== "uploaded" ? ` <span class="muted">${escapeHtml(r.last_error)}</span>` : "") +
        (r.status === "uploaded" ? ` <a href="/throws/${r.id}" data-link>open</a>` : "") +
        (r.status === "draft" ? ` <button type="button" data-open>open</button> <button type="button" class="secondary" data-discard>discard</button>` : "");
      li.querySelector("[data-open]")?.addEventListener("click", () => actions.open(r.id));
      li.querySelector("[data-discard]")?.addEventListener("click", () => actions.discard(r.id));
      return li;
    }),
  );
}

// Distance after the throw (issue 23): the discus lands after Save, so the capture screen keeps
// the last uploaded throws with a distance box each; typing a distance (Enter or leaving the box)
// sends it to the server. The save form's own distance box stays for whoever has it at once.
import { api, call } from "../api/client";
import { formatSpeed } from "../app/speed-format";
import type { StoredThrow } from "../storage/throw-db";

export const QUICK_DISTANCE_ROWS = 3;

/** A typed distance as the server takes it: metres 0-120, or null for an empty box. */
export function parseDistance_m(text: string): number | null | "invalid" {
  const t = text.trim().replace(",", ".");
  if (t === "") return null;
  const v = Number(t);
  return Number.isFinite(v) && v >= 0 && v <= 120 ? v : "invalid";
}

export function renderQuickDistances(host: HTMLElement, rows: readonly StoredThrow[]): void {
  const recent = rows.filter((r) => r.status === "uploaded").slice(0, QUICK_DISTANCE_ROWS);
  host.hidden = recent.length === 0;
  const list = host.querySelector<HTMLElement>("[data-role=quick-distance-rows]")!;
  const known = new Set(recent.map((r) => r.id));
  // rows being typed in stay as they are
  for (const li of [...list.children] as HTMLElement[]) if (!known.has(li.dataset.id ?? "")) li.remove();
  recent.forEach((r, i) => {
    let li = list.querySelector<HTMLLIElement>(`li[data-id="${r.id}"]`);
    if (!li) {
      li = document.createElement("li");
      li.dataset.id = r.id;
      const when = new Date(r.created_ms).toLocaleTimeString(undefined, { hour: "2-digit", minute: "2-digit", second: "2-digit" });
      li.innerHTML = `<label>${when} · ${escapeText(r.athlete_name)} · ${formatSpeed(r.device_peak_speed_mps)} (device) <input type="text" inputmode="decimal" name="quick-distance" placeholder="m" aria-label="Distance in metres of the throw at ${when}, ${escapeText(r.athlete_name)}" value="${r.measured_distance_m ?? ""}" /></label> <span class="muted" data-role="quick-distance-state" role="status"></span>`;
      const input = li.querySelector<HTMLInputElement>("input")!;
      const state = li.querySelector<HTMLElement>("[data-role=quick-distance-state]")!;
      const send = () => {
        const value = parseDistance_m(input.value);
        if (value === "invalid") {
          state.textContent = `expected metres 0-120, got "${input.value}"`;
          return;
        }
        if (input.dataset.sent === String(value)) return;
        state.textContent = "saving…";
        call(api.PATCH("/api/throws/{throw_id}", { params: { path: { throw_id: r.id } }, body: { measured_distance_m: value } }))
          .then(() => {
            input.dataset.sent = String(value);
            state.textContent = value === null ? "cleared" : "saved";
          })
          .catch((error: unknown) => (state.textContent = `not saved: ${(error as Error).message}`));
      };
      input.addEventListener("change", send);
      input.addEventListener("keydown", (e) => {
        if (e.key === "Enter") send();
      });
    }
    if (list.children[i] !== li) list.insertBefore(li, list.children[i] ?? null);
  });
}

function escapeText(text: string): string {
  return text.replace(/[&<>"']/g, (c) => `&#${c.charCodeAt(0)};`);
}

export const QUICK_DISTANCE_HTML = `
  <section class="card" data-role="quick-distance" hidden>
    <h2>Distances of the last throws</h2>
    <p class="muted">Type each distance once the discus has landed; it goes to the server at once.</p>
    <ul class="quick-distance" data-role="quick-distance-rows"></ul>
  </section>`;

// The squad setting "athletes see the leaderboard" (off by default): the coach's choice whether
// the squad's athletes may read the squad comparison, teammates' names and statistics included.
// The server enforces it (403 for athletes while off); this is the coach's switch for it.
import { api, call, type SquadPublic } from "../api/client";
import { escapeHtml } from "../app/dom";

export function mountLeaderboardToggle(host: HTMLElement, squads: SquadPublic[], select: HTMLSelectElement): void {
  const label = document.createElement("label");
  label.dataset.role = "athletes-see-leaderboard";
  label.innerHTML = `<input type="checkbox" name="athletes_see_leaderboard" /> Athletes see the leaderboard <span class="muted" data-role="leaderboard-status"></span>`;
  host.append(label);
  const box = label.querySelector("input") as HTMLInputElement;
  const status = label.querySelector("[data-role=leaderboard-status]") as HTMLElement;
  const current = () => squads.find((s) => s.id === Number(select.value));
  const show = () => {
    box.checked = current()?.athletes_see_leaderboard ?? false;
    status.textContent = "";
  };
  select.addEventListener("change", show);
  box.addEventListener("change", async (event) => {
    event.stopPropagation(); // not a filter: the dashboard need not reload
    const squad = current();
    if (!squad) return;
    box.disabled = true;
    try {
      const updated = await call(api.PATCH("/api/squads/{squad_id}", {
        params: { path: { squad_id: squad.id } },
        body: { athletes_see_leaderboard: box.checked },
      }));
      squads[squads.indexOf(squad)] = updated;
      status.textContent = updated.athletes_see_leaderboard ? "(shared with the squad)" : "(coaches only)";
    } catch (error) {
      box.checked = !box.checked;
      status.innerHTML = `<span class="error">${escapeHtml((error as Error).message)}</span>`;
    } finally {
      box.disabled = false;
    }
  });
  show();
}

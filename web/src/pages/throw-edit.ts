// Editing a saved throw: the athlete it belongs to (a throw saved to the wrong one moves), its
// session, implement, distance, notes and tags. One PATCH; the server checks who may do it.
import { api, call, type AthletePublic, type ThrowDetail, type ThrowPublic } from "../api/client";
import { el, escapeHtml } from "../app/dom";
import { sessionLabel, type SessionPublic } from "../app/training-sessions";

export function parseTags(text: string): string[] {
  return [...new Set(text.split(",").map((t) => t.trim()).filter((t) => t.length > 0))];
}

export function editFormHtml(detail: ThrowDetail, athletes: AthletePublic[]): string {
  const tags = (detail as { tags?: string[] }).tags ?? [];
  return `
    <form class="grid-form" data-role="edit-form">
      <label>Athlete <select name="athlete_id">${athletes.map((a) => `<option value="${a.id}" ${a.id === detail.athlete_id ? "selected" : ""}>${escapeHtml(a.name)}</option>`).join("")}</select></label>
      <label>Session <select name="session_id"></select></label>
      <label>Implement (kg) <input name="implement_kg" type="number" min="0.5" max="10" step="0.25" value="${detail.implement_kg}" required /></label>
      <label>Distance (m) <input name="measured_distance_m" type="number" min="0" max="120" step="0.01" value="${detail.measured_distance_m ?? ""}" placeholder="optional" /></label>
      <label class="wide">Tags <input name="tags" value="${escapeHtml(tags.join(", "))}" placeholder="comma separated, e.g. wind, new technique" /></label>
      <label class="wide">Notes <textarea name="notes" rows="2" maxlength="5000">${escapeHtml(detail.notes)}</textarea></label>
      <div class="row wide"><button type="submit" data-role="edit-save">Save changes</button></div>
    </form>
    <p role="status" data-role="edit-result"></p>`;
}

/** Wires the form: the session list follows the chosen athlete's squad. Resolves the saved
 * throw each time the coach saves. */
export function wireEditForm(root: HTMLElement, detail: ThrowDetail, athletes: AthletePublic[], sessions: SessionPublic[], onSaved: (saved: ThrowPublic) => void): void {
  const form = el<HTMLFormElement>(root, "edit-form");
  const athleteSelect = form.querySelector<HTMLSelectElement>("select[name=athlete_id]")!;
  const sessionSelect = form.querySelector<HTMLSelectElement>("select[name=session_id]")!;
  const fillSessions = (keep: number | null) => {
    const squad = athletes.find((a) => a.id === Number(athleteSelect.value))?.squad_id;
    const own = sessions.filter((s) => s.squad_id === squad);
    sessionSelect.innerHTML =
      `<option value="">— none —</option>` +
      own.map((s) => `<option value="${s.id}" ${s.id === keep ? "selected" : ""}>${escapeHtml(sessionLabel(s))}</option>`).join("");
  };
  fillSessions(detail.session_id);
  athleteSelect.addEventListener("change", () => fillSessions(Number(sessionSelect.value) || null));
  form.addEventListener("submit", (event) => {
    event.preventDefault();
    const data = new FormData(form);
    const distance = String(data.get("measured_distance_m") ?? "").trim();
    const session = String(data.get("session_id") ?? "");
    const body = {
      athlete_id: Number(data.get("athlete_id")),
      session_id: session === "" ? null : Number(session),
      implement_kg: Number(data.get("implement_kg")),
      measured_distance_m: distance === "" ? null : Number(distance),
      notes: String(data.get("notes") ?? ""),
      tags: parseTags(String(data.get("tags") ?? "")),
    };
    const result = el(root, "edit-result");
    result.textContent = "Saving…";
    call(api.PATCH("/api/throws/{throw_id}", { params: { path: { throw_id: detail.id } }, body }))
      .then((saved) => {
        result.textContent = "Saved.";
        onSaved(saved);
      })
      .catch((error: unknown) => {
        result.textContent = `Not saved: ${(error as Error).message}`;
      });
  });
}

// One training session across athletes (issue 23): who threw what, in order, each throw numbered,
// and the distances typed in a row (Enter goes to the next throw's box; each is sent at once).
import { api, call, type AthletePublic, type ThrowPublic } from "../api/client";
import type { AppContext } from "../app/context";
import { escapeHtml } from "../app/dom";
import type { Page } from "../app/router";
import { speedHtml, type SpeedInterval } from "../app/speed-format";
import { loadSessions, sessionLabel } from "../app/training-sessions";
import { parseDistance_m } from "../capture/quick-distance";
import { simulatedBadge } from "../views/simulated-badge";

function timeOf(iso: string): string {
  const d = new Date(iso);
  return Number.isNaN(d.getTime()) ? iso : d.toLocaleTimeString(undefined, { hour: "2-digit", minute: "2-digit", second: "2-digit" });
}

export function page(ctx: AppContext): Page {
  return {
    async mount(root, params) {
      if (!ctx.user) {
        root.innerHTML = `<section class="card narrow"><h1>Session</h1><p><a href="/login" data-link>Log in</a> to see this session.</p></section>`;
        return () => {};
      }
      const sessionId = Number(params.session_id);
      root.innerHTML = `<section class="card"><h1>Session</h1><p class="muted">Loading…</p></section>`;
      let throws: ThrowPublic[];
      let athletes: AthletePublic[];
      let sessions;
      try {
        [throws, athletes, { sessions }] = await Promise.all([
          call(api.GET("/api/throws", { params: { query: { session_id: sessionId, limit: 1000 } } })),
          call(api.GET("/api/athletes")),
          loadSessions(ctx.db),
        ]);
      } catch (error) {
        root.innerHTML = `<section class="card"><h1>Session</h1><p class="error">${escapeHtml((error as Error).message)}</p></section>`;
        return () => {};
      }
      const session = sessions.find((s) => s.id === sessionId);
      const ordered = [...throws].sort((a, b) => a.captured_at.localeCompare(b.captured_at) || a.id.localeCompare(b.id));
      const name = (id: number) => athletes.find((a) => a.id === id)?.name ?? `athlete ${id}`;
      const canEdit = ctx.user.role !== "athlete";
      root.innerHTML = `
        <section class="card">
          <h1 data-role="session-title">Session ${escapeHtml(session ? sessionLabel(session, sessions) : String(sessionId))}</h1>
          <p class="muted">${ordered.length} ${ordered.length === 1 ? "throw" : "throws"} by ${new Set(ordered.map((t) => t.athlete_id)).size} athletes, in the order thrown.${canEdit ? " Type the distances in a row: Enter goes to the next throw." : ""}</p>
          <table class="session-table" data-role="session-table">
            <caption class="visually-hidden">Throws of the session in order</caption>
            <thead><tr><th scope="col" class="num">#</th><th scope="col">Time</th><th scope="col">Athlete</th><th scope="col" class="num">Implement</th><th scope="col" class="num">Release speed</th><th scope="col" class="num">Distance (m)</th></tr></thead>
            <tbody>${ordered
              .map((t, i) => `<tr data-throw-id="${t.id}">
                <td class="num">${i + 1}</td><td><a href="/throws/${t.id}" data-link>${timeOf(t.captured_at)}</a></td>
                <td><a href="/history/${t.athlete_id}" data-link>${escapeHtml(name(t.athlete_id))}</a></td>
                <td class="num">${t.implement_kg} kg</td><td class="num">${speedHtml(t.peak_speed_mps, t as SpeedInterval)} ${simulatedBadge(t)}</td>
                <td class="num">${canEdit ? `<input type="text" inputmode="decimal" name="distance" aria-label="Distance in metres, throw ${i + 1}, ${escapeHtml(name(t.athlete_id))}" value="${t.measured_distance_m ?? ""}" /> <span class="muted" data-role="distance-state" role="status"></span>` : (t.measured_distance_m ?? "–")}</td>
              </tr>`)
              .join("") || `<tr><td colspan="6" class="muted">No throws in this session yet.</td></tr>`}</tbody>
          </table>
        </section>`;
      const inputs = [...root.querySelectorAll<HTMLInputElement>("input[name=distance]")];
      inputs.forEach((input, i) => {
        const row = input.closest("tr")!;
        const state = row.querySelector<HTMLElement>("[data-role=distance-state]")!;
        const send = () => {
          const value = parseDistance_m(input.value);
          if (value === "invalid") {
            state.textContent = `expected metres 0-120, got "${input.value}"`;
            return;
          }
          state.textContent = "saving…";
          call(api.PATCH("/api/throws/{throw_id}", { params: { path: { throw_id: row.dataset.throwId! } }, body: { measured_distance_m: value } }))
            .then(() => (state.textContent = "saved"))
            .catch((error: unknown) => (state.textContent = `not saved: ${(error as Error).message}`));
        };
        input.addEventListener("change", send);
        input.addEventListener("keydown", (e) => {
          if (e.key !== "Enter") return;
          e.preventDefault();
          inputs[i + 1]?.focus();
          if (!inputs[i + 1]) input.blur(); // the last one: leaving it sends it
        });
      });
      return () => {};
    },
  };
}

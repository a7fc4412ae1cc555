// One throw from the server: the same 3D view and chart as the capture page, drawn from the
// server's trajectory; its numbers and flags; edit and delete (with undo); optionally a second
// throw overlaid, aligned at release, with the differences side by side.
import { api, call, downloadCsv, type AthletePublic, type ThrowDetail, type ThrowPublic } from "../api/client";
import type { AppContext } from "../app/context";
import { el, escapeHtml, fmt, fmtDate } from "../app/dom";
import { releaseHeightWords } from "../app/height-words";
import { openAthleteReport } from "../app/athlete-report";
import type { Page } from "../app/router";
import { formatSpeed, formatSpeedChange, rangeReason, rangeWords, speedHtml, type SpeedInterval } from "../app/speed-format";
import { loadSessions, sessionLabel, type SessionPublic } from "../app/training-sessions";
import { PendingDelete } from "../app/undoable-delete";
import { pathFromServer } from "../capture/session-path";
import { alignAtRelease } from "../scene/align";
import { highgBadge } from "../views/highg-badge";
import { simulatedBadge } from "../views/simulated-badge";
import { includeToggleHtml, verificationBadge } from "../views/verification-badge"; // issue 24 row 11 hook
import { ThrowView } from "../views/throw-view";
import { withReleaseRange } from "../charts/release-range";
import { mountVideoPanel, type VideoPanel } from "../video/video-panel"; // issue 21 hook
import { editFormHtml, wireEditForm } from "./throw-edit";
import "./throw-page.css";

function fetchThrow(id: string): Promise<ThrowDetail> {
  return call(api.GET("/api/throws/{throw_id}", { params: { path: { throw_id: id }, query: { max_points: 3000 } } }));
}

function pathOf(detail: ThrowDetail, label: string, athlete: AthletePublic | undefined) {
  return withReleaseRange(detail, pathFromServer(
    detail.server_trajectory,
    { peak_time_s: detail.peak_time_s, release_height_m: detail.release_height_m, wrist_height_m: athlete?.standing_wrist_height_m ?? null },
    label,
  ));
}

function tagsOf(t: ThrowPublic): string[] {
  return (t as { tags?: string[] }).tags ?? [];
}

/** This throw, the compared one and the difference, for the three figures a coach compares. */
function differencesHtml(a: ThrowDetail, b: ThrowDetail, athletes: AthletePublic[]): string {
  const wrist = (t: ThrowDetail) => athletes.find((x) => x.id === t.athlete_id)?.standing_wrist_height_m ?? null;
  const heightA = releaseHeightWords(a.release_height_m, wrist(a));
  const heightB = releaseHeightWords(b.release_height_m, wrist(b));
  const signed = (v: number | null, digits: number, unit: string) => (v === null ? "–" : `${v > 0 ? "+" : v < 0 ? "−" : ""}${Math.abs(v).toFixed(digits)} ${unit}`);
  const diff = (x: number | null | undefined, y: number | null | undefined) => (x === null || x === undefined || y === null || y === undefined ? null : x - y);
  const speedDiff = diff(a.peak_speed_mps, b.peak_speed_mps);
  const speedDiffText = formatSpeedChange(speedDiff);
  const bothAboveGround = wrist(a) !== null && wrist(b) !== null;
  return `
    <table class="compare-table" data-role="differences">
      <thead><tr><th scope="col"><span class="visually-hidden">Figure</span></th><th scope="col" class="num">This throw</th><th scope="col" class="num compared-head">Compared</th><th class="num">Difference</th></tr></thead>
      <tbody>
        <tr data-row="peak"><th>Release speed</th><td class="num">${speedHtml(a.peak_speed_mps, a as SpeedInterval)}</td><td class="num">${speedHtml(b.peak_speed_mps, b as SpeedInterval)}</td><td class="num" data-value="${speedDiff ?? ""}">${speedDiffText}</td></tr>
        <tr data-row="angle"><th>Release angle</th><td class="num">${fmt(a.release_angle_deg, 1, "°")}</td><td class="num">${fmt(b.release_angle_deg, 1, "°")}</td><td class="num">${signed(diff(a.release_angle_deg, b.release_angle_deg), 1, "°")}</td></tr>
        <tr data-row="height"><th>Release height ${bothAboveGround ? "(above the ground)" : "(above the start position)"}</th><td class="num">${fmt(bothAboveGround ? heightA.value_m : a.release_height_m, 2, "m")}</td><td class="num">${fmt(bothAboveGround ? heightB.value_m : b.release_height_m, 2, "m")}</td><td class="num">${signed(diff(bothAboveGround ? heightA.value_m : a.release_height_m, bothAboveGround ? heightB.value_m : b.release_height_m), 2, "m")}</td></tr>
      </tbody>
    </table>
    <p class="muted">Aligned at release: the compared throw is moved so that its release happens at the same time and place, heading the same way; heights are each throw's own.</p>`;
}

export function page(ctx: AppContext): Page {
  return {
    async mount(root, params) {
      const id = params.throw_id ?? "";
      const compareId = new URLSearchParams(location.search).get("compare");
      if (!ctx.user) {
        root.innerHTML = `<section class="card narrow"><h1>Throw</h1><p><a href="/login" data-link>Log in</a> to see this throw.</p></section>`;
        return () => {};
      }
      let detail: ThrowDetail;
      let other: ThrowDetail | null = null;
      let athletes: AthletePublic[] = [];
      let sessions: SessionPublic[] = [];
      try {
        [detail, other, athletes, { sessions }] = await Promise.all([
          fetchThrow(id),
          compareId ? fetchThrow(compareId) : Promise.resolve(null),
          call(api.GET("/api/athletes")),
          loadSessions(ctx.db),
        ]);
      } catch (error) {
        root.innerHTML = `<section class="card"><h1>Throw</h1><p class="error" data-role="error">${escapeHtml((error as Error).message)}</p></section>`;
        return () => {};
      }
      const athlete = athletes.find((a) => a.id === detail.athlete_id);
      const session = sessions.find((s) => s.id === detail.session_id);
      const height = releaseHeightWords(detail.release_height_m, athlete?.standing_wrist_height_m ?? null);
      const tags = tagsOf(detail);
      const label = `${fmtDate(detail.captured_at)}`;
      root.innerHTML = `
        <section class="card" data-role="throw-card">
          <p class="row"><a href="/history/${detail.athlete_id}" data-link>← History</a> <button type="button" class="secondary" data-role="report">Athlete report</button></p>
          <h1>Throw of ${escapeHtml(label)}</h1>
          <p class="muted">${escapeHtml(athlete?.name ?? `athlete ${detail.athlete_id}`)}${session ? ` · session <a href="/sessions/${session.id}" data-link>${escapeHtml(sessionLabel(session, sessions))}</a>` : ""}${tags.length ? ` · ${tags.map((t) => `<span class="badge" data-role="tag">${escapeHtml(t)}</span>`).join(" ")}` : ""}</p>
          <div class="peaks">
            <div>Release speed <strong data-role="peak" data-value="${detail.peak_speed_mps}">${speedHtml(detail.peak_speed_mps, { ...detail, peak_speed_low_mps: null } as SpeedInterval)}</strong> ${highgBadge(detail)}${simulatedBadge(detail)}${verificationBadge(detail)}</div>
          </div>
          <p data-role="peak-range">${escapeHtml(rangeWords(detail.peak_speed_mps, detail as SpeedInterval) ?? "")}</p>
          <p class="muted" data-role="range-reason">${escapeHtml(rangeReason(detail.peak_speed_mps, detail as SpeedInterval) ?? "")}</p>
          <dl class="status">
            <dt>Peak at</dt><dd>${fmt(detail.peak_time_s, 2, "s")}</dd>
            <dt>Release height</dt><dd data-role="release-height" title="${escapeHtml(height.detail ?? "measured from where the hand was still before the throw")}">${escapeHtml(height.text)}</dd>
            <dt>Release angle</dt><dd>${fmt(detail.release_angle_deg, 1, "°")}</dd>
            <dt>Implement</dt><dd>${detail.implement_kg} kg</dd>
            <dt>Measured distance</dt><dd>${fmt(detail.measured_distance_m, 2, "m")}</dd>
            <dt>Device said</dt><dd>${formatSpeed(detail.device_peak_speed_mps)}</dd>
            <dt>Sensor</dt><dd>${escapeHtml(detail.sensor_model)} · ${detail.sample_rate_hz.toFixed(0)} Hz · firmware ${escapeHtml(detail.firmware)}</dd>
            <dt>Processed by</dt><dd>${escapeHtml(detail.pipeline_version)}</dd>
            ${detail.notes ? `<dt>Notes</dt><dd data-role="notes">${escapeHtml(detail.notes)}</dd>` : ""}
          </dl>
          <h2 class="sub">Data quality</h2>
          <ul class="flags" data-role="flags">${(detail.flag_messages.length ? detail.flag_messages.map((f) => f.message) : ["no problems found in the data"]).map((m) => `<li>${escapeHtml(m)}</li>`).join("")}</ul>
        </section>
        <section class="card" data-role="view-card"><div data-role="view"></div></section>
        <section class="card" data-role="manage-card">
          <div class="row">
            <label>Compare with <select data-role="compare"><option value="">—</option></select></label>
            <button type="button" class="secondary" data-role="csv">Download CSV</button>
          </div>
          ${other ? differencesHtml(detail, other, athletes) : ""}
          ${ctx.user.role === "athlete" ? "" : `<div class="row">${includeToggleHtml(detail)}</div><details data-role="edit"><summary>Edit this throw</summary>${editFormHtml(detail, athletes)}</details>
          <div class="row"><button type="button" class="secondary danger" data-role="delete">Delete this throw</button></div>`}
        </section>
        <section class="card" data-role="undo-bar" hidden>
          <p role="status"><span data-role="undo-text"></span> <button type="button" data-role="undo">Undo</button></p>
        </section>`;
      const view = new ThrowView(el(root, "view"));
      const main = pathOf(detail, "this throw", athlete);
      view.show(main, other ? alignAtRelease(main, pathOf(other, "compared throw", athletes.find((a) => a.id === other!.athlete_id))) : null);
      let video: VideoPanel | null = null; // issue 21 hook: the clip beside the path, on one time axis
      void mountVideoPanel(el(root, "view-card"), detail, view, other).then((panel) => (video = panel));
      el(root, "csv").addEventListener("click", () => void downloadCsv(`/api/throws/${detail.id}/export.csv`, `throw-${detail.id}.csv`));
      el(root, "report").addEventListener("click", () => void openAthleteReport(detail.athlete_id).catch((e: unknown) => alert((e as Error).message)));
      const select = el<HTMLSelectElement>(root, "compare");
      select.addEventListener("change", () => ctx.go(select.value ? `/throws/${detail.id}?compare=${select.value}` : `/throws/${detail.id}`));
      void call(api.GET("/api/throws", { params: { query: { athlete_id: detail.athlete_id, limit: 50 } } })).then((rows: ThrowPublic[]) => {
        for (const t of rows) {
          if (t.id === detail.id) continue;
          const option = document.createElement("option");
          option.value = t.id;
          option.textContent = `${fmtDate(t.captured_at)} · ${formatSpeed(t.peak_speed_mps)}`;
          option.selected = t.id === compareId;
          select.append(option);
        }
      }).catch(() => {});
      if (ctx.user.role === "athlete") return () => (video?.dispose(), view.dispose()); // the coach edits; the server refuses an athlete too
      wireEditForm(root, detail, athletes, sessions, () => ctx.go(location.pathname + location.search));
      root.querySelector<HTMLButtonElement>('[data-role="include-unverified"]')?.addEventListener("click", (event) => {
        const include = (event.currentTarget as HTMLButtonElement).dataset.include === "true";
        void call(api.PATCH("/api/throws/{throw_id}", { params: { path: { throw_id: detail.id } }, body: { include_unverified: include } }))
          .then(() => ctx.go(location.pathname + location.search))
          .catch((e: unknown) => alert((e as Error).message));
      });

      // Delete with undo: the card folds away at once; the delete is sent when the window ends.
      let pending: PendingDelete | null = null;
      el(root, "delete").addEventListener("click", () => {
        const cards = [el(root, "throw-card"), el(root, "view-card"), el(root, "manage-card")];
        cards.forEach((c) => (c.hidden = true));
        const bar = el(root, "undo-bar");
        bar.hidden = false;
        const undo = el<HTMLButtonElement>(root, "undo");
        undo.hidden = false;
        const deletion = new PendingDelete(() => call(api.DELETE("/api/throws/{throw_id}", { params: { path: { throw_id: detail.id } } })).then(() => {}));
        pending = deletion;
        el(root, "undo-text").textContent = `Throw of ${label} deleted.`;
        bar.dataset.state = "pending";
        undo.focus();
        deletion.outcome.then(
          (outcome) => {
            if (outcome === "undone") {
              cards.forEach((c) => (c.hidden = false));
              bar.hidden = true;
              bar.dataset.state = "undone";
              return;
            }
            bar.dataset.state = "deleted";
            undo.hidden = true;
            el(root, "undo-text").innerHTML = `Throw of ${escapeHtml(label)} deleted. <a href="/history/${detail.athlete_id}" data-link>← History</a>`;
          },
          (error: unknown) => {
            cards.forEach((c) => (c.hidden = false));
            bar.dataset.state = "failed";
            undo.hidden = true;
            el(root, "undo-text").textContent = `Not deleted: ${(error as Error).message}`;
          },
        );
      });
      el(root, "undo").addEventListener("click", () => pending?.undo());
      return () => {
        void pending?.flush(); // leaving the page: the delete goes now
        video?.dispose(); // issue 21 hook
        view.dispose();
      };
    },
  };
}

// One throw from the server: the same 3D view and chart as the capture page, drawn from the
// server's trajectory; its numbers and flags; optionally a second throw overlaid.
import { api, call, downloadCsv, type ThrowDetail, type ThrowPublic } from "../api/client";
import type { AppContext } from "../app/context";
import { el, escapeHtml, fmt, fmtDate } from "../app/dom";
import type { Page } from "../app/router";
import { pathFromServer } from "../capture/session-path";
import { highgBadge } from "../views/highg-badge";
import { ThrowView } from "../views/throw-view";

function fetchThrow(id: string): Promise<ThrowDetail> {
  return call(api.GET("/api/throws/{throw_id}", { params: { path: { throw_id: id }, query: { max_points: 3000 } } }));
}

function pathOf(detail: ThrowDetail, label: string) {
  return pathFromServer(detail.server_trajectory, { peak_time_s: detail.peak_time_s, release_height_m: detail.release_height_m }, label);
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
      try {
        [detail, other] = await Promise.all([fetchThrow(id), compareId ? fetchThrow(compareId) : Promise.resolve(null)]);
      } catch (error) {
        root.innerHTML = `<section class="card"><h1>Throw</h1><p class="error" data-role="error">${escapeHtml((error as Error).message)}</p></section>`;
        return () => {};
      }
      const label = `${fmtDate(detail.captured_at)}`;
      root.innerHTML = `
        <section class="card">
          <p><a href="/history/${detail.athlete_id}" data-link>← History</a></p>
          <h1>Throw of ${escapeHtml(label)}</h1>
          <div class="peaks">
            <div>Peak hand speed <strong data-role="peak" data-value="${detail.peak_speed_mps}">${fmt(detail.peak_speed_mps, 2, "m/s")}</strong> ${highgBadge(detail)}</div>
            ${other ? `<div>Compared with <strong style="color:#f08a24">${fmt(other.peak_speed_mps, 2, "m/s")}</strong> (${escapeHtml(fmtDate(other.captured_at))})</div>` : ""}
          </div>
          <dl class="status">
            <dt>Peak at</dt><dd>${fmt(detail.peak_time_s, 2, "s")}</dd>
            <dt>Release height</dt><dd>${fmt(detail.release_height_m, 2, "m")}</dd>
            <dt>Release angle</dt><dd>${fmt(detail.release_angle_deg, 1, "°")}</dd>
            <dt>Implement</dt><dd>${detail.implement_kg} kg</dd>
            <dt>Measured distance</dt><dd>${fmt(detail.measured_distance_m, 2, "m")}</dd>
            <dt>Device said</dt><dd>${fmt(detail.device_peak_speed_mps, 2, "m/s")}</dd>
            <dt>Sensor</dt><dd>${escapeHtml(detail.sensor_model)} · ${detail.sample_rate_hz.toFixed(0)} Hz · firmware ${escapeHtml(detail.firmware)}</dd>
            <dt>Processed by</dt><dd>${escapeHtml(detail.pipeline_version)}</dd>
            ${detail.notes ? `<dt>Notes</dt><dd>${escapeHtml(detail.notes)}</dd>` : ""}
          </dl>
          <h3>Data quality</h3>
          <ul class="flags" data-role="flags">${(detail.flag_messages.length ? detail.flag_messages.map((f) => f.message) : ["no problems found in the data"]).map((m) => `<li>${escapeHtml(m)}</li>`).join("")}</ul>
          <div class="row">
            <label>Compare with <select data-role="compare"><option value="">—</option></select></label>
            <button type="button" class="secondary" data-role="csv">Download CSV</button>
          </div>
        </section>
        <section class="card"><div data-role="view"></div></section>`;
      const view = new ThrowView(el(root, "view"));
      view.show(pathOf(detail, "this throw"), other ? pathOf(other, "compared throw") : null);
      el(root, "csv").addEventListener("click", () => void downloadCsv(`/api/throws/${detail.id}/export.csv`, `throw-${detail.id}.csv`));
      const select = el<HTMLSelectElement>(root, "compare");
      select.addEventListener("change", () => ctx.go(select.value ? `/throws/${detail.id}?compare=${select.value}` : `/throws/${detail.id}`));
      void call(api.GET("/api/throws", { params: { query: { athlete_id: detail.athlete_id, limit: 50 } } })).then((rows: ThrowPublic[]) => {
        for (const t of rows) {
          if (t.id === detail.id) continue;
          const option = document.createElement("option");
          option.value = t.id;
          option.textContent = `${fmtDate(t.captured_at)} · ${fmt(t.peak_speed_mps, 2, "m/s")}`;
          option.selected = t.id === compareId;
          select.append(option);
        }
      }).catch(() => {});
      return () => view.dispose();
    },
  };
}

// The throw on the capture page: its peak speed, release angle and height, the 3D view and the
// chart, the quality notes, the Save form (athlete, session, implement, distance, notes) and the
// throws kept on this phone. It receives throws from the page (capture-page.ts) and never
// touches Bluetooth. Issues 21 and 23 hook their result display, distance entry and video clip
// here (see web/README.md, "The capture page's modules").
import { api, call, type AthletePublic, type ThrowDetail } from "../../api/client";
import type { AppContext } from "../../app/context";
import { el, fmt } from "../../app/dom";
import { releaseHeightWords } from "../../app/height-words";
import { loadAthletes } from "../../app/session";
import { formatSpeed, setSpeedUnit, speedUnit, type SpeedInterval } from "../../app/speed-format";
import { renderSpeedWords } from "../../capture/speed-words-view"; // i23 hook
import { withReleaseRange } from "../../charts/release-range"; // i23 hook
import { renderQuickDistances } from "../../capture/quick-distance"; // i23 hook
import { clearResult, previousRefusedWords, previousServerWords, previousWords, resultArrived, type PreviousOutcome } from "../../capture/one-throw"; // i23 hook
import { createSession, lastChoice, loadSessions, rememberChoice, sessionLabel, type SessionPublic } from "../../app/training-sessions";
import { qualityNotes } from "../../capture/quality";
import type { TransferProgress } from "../../capture/transfer";
import { releaseFromPath } from "../../capture/release";
import { pathFromServer, pathFromSession, peakSpeed_mps } from "../../capture/session-path";
import { decodeCaptureLog } from "../../frame-spec";
import type { PathData } from "../../scene/path-data";
import { allThrows, deleteThrow, getThrow, type StoredThrow } from "../../storage/throw-db";
import { renderLocalThrows } from "../../views/local-throws";
import { ThrowView } from "../../views/throw-view";

export interface ShownThrow {
  id: string;
  kind: "moladis" | "legacy";
  path: PathData | null;
  devicePeak_mps: number | null;
  /** The server's result once uploaded: its numbers replace the device's on screen. */
  server: ThrowDetail | null;
}

/** Timings the browser tests read (reported in web/README.md, not asserted). */
export interface Metrics {
  lastNotification_ms: number;
  /** The capture log checked and decoded (decodeCaptureLog done). */
  verified_ms: number;
  /** The scene built and the path handed to it (before its first render). */
  viewReady_ms: number;
  pathDrawn_ms: number;
  transfer: TransferProgress | null;
}
declare global {
  interface Window {
    moladisMetrics?: Metrics;
  }
}

export class ResultPanel {
  private view: ThrowView | null = null;
  private shown: ShownThrow | null = null;
  /** i23 hook: a throw saved off screen (Save & next, or when the next arrived), whose server
   * answer goes on the previous-throw line when its upload has answered. */
  private savedAway: string | null = null;
  private athletes: AthletePublic[] = [];
  private sessions: SessionPublic[] = [];

  constructor(
    private readonly root: HTMLElement,
    private readonly ctx: AppContext,
    /** Runs a handler and shows what it throws (the page's error box). */
    private readonly guard: (fn: () => Promise<unknown>) => Promise<void>,
    /** Save & next: the page puts Start capture under the thumb. */
    private readonly onReadyForNext: () => void,
  ) {
    el(root, "unit-toggle").addEventListener("click", () => {
      setSpeedUnit(speedUnit() === "mps" ? "kmh" : "mps");
      this.renderResult();
      if (this.shown?.path) this.view?.redrawChart();
    });
    el<HTMLSelectElement>(root, "session").addEventListener("change", () => this.sessionChanged());
    el<HTMLSelectElement>(root, "athlete").addEventListener("change", () => {
      this.fillSessions();
      this.renderResult();
      // the ground follows the athlete's standing wrist height
      const wrist = this.chosenAthlete()?.standing_wrist_height_m ?? null;
      const path = this.shown?.path;
      if (path && this.view && path.wrist_height_m !== wrist) {
        path.wrist_height_m = wrist;
        this.view.show(path);
      }
    });
    el<HTMLFormElement>(root, "save-form").addEventListener("submit", (event) => {
      event.preventDefault();
      const next = (event as SubmitEvent).submitter?.dataset.role === "save-next";
      void this.guard(() => this.save(next));
    });
    ctx.queue.subscribe(() => void this.renderLocalThrows()); // for the life of the tab, like the page
  }

  get shownId(): string | null {
    return this.shown?.id ?? null;
  }

  /** Back on screen: the login may have changed, and uploads may have finished meanwhile. */
  refresh(): void {
    void this.fillAthletes();
    void this.renderLocalThrows();
  }

  /** A transfer started with nothing on screen: lay out the 3D view and compile its shaders
   * while the data arrives, so the throw draws quickly once it is in. */
  async prepareForTransfer(): Promise<void> {
    if (this.shown) {
      // i23 hook: one throw at a time. The old number leaves the screen at once; what became of
      // that throw (saved, or kept on this phone) is said when its save has answered.
      const outcome = this.previousOut(); // takes the shown throw before its first await
      clearResult(this.root, { kind: "none" });
      const note = this.root.querySelector<HTMLElement>("[data-role=previous-note]");
      const words = previousWords(await outcome);
      if (note) note.textContent = words;
      return;
    }
    const section = el(this.root, "throw");
    section.hidden = false;
    section.dataset.waiting = "true";
    this.view ??= new ThrowView(el(this.root, "throw-view"), { chartHost: el(this.root, "chart-host") });
    this.view.warmUp();
  }

  async showThrow(shown: ShownThrow, notes: string[]): Promise<void> {
    shown.devicePeak_mps = shown.path ? peakSpeed_mps(shown.path) : null;
    this.shown = shown;
    const section = el(this.root, "throw");
    section.hidden = false;
    delete section.dataset.waiting;
    this.view ??= new ThrowView(el(this.root, "throw-view"), { chartHost: el(this.root, "chart-host") });
    el(this.root, "throw-view").hidden = shown.path === null; // no device trajectory: wait for the server's
    if (shown.path) shown.path.wrist_height_m = this.chosenAthlete()?.standing_wrist_height_m ?? null;
    if (shown.path) {
      const off = this.view.pathView?.onRender(() => {
        off?.();
        if (window.moladisMetrics) window.moladisMetrics.pathDrawn_ms = performance.now();
      });
      this.view.show(shown.path);
      if (window.moladisMetrics && !window.moladisMetrics.viewReady_ms) window.moladisMetrics.viewReady_ms = performance.now();
    }
    this.renderResult();
    resultArrived(this.root); // i23 hook
    this.renderFlags(notes);
    el(this.root, "save").hidden = shown.kind !== "moladis";
    el(this.root, "save-result").textContent = "";
    this.setSaveDisabled(false);
  }

  setSaveDisabled(disabled: boolean): void {
    el<HTMLButtonElement>(this.root, "save-button").disabled = disabled;
    el<HTMLButtonElement>(this.root, "save-next").disabled = disabled;
  }

  /** The one peak number the coach reads: the server's once uploaded, the device's until then
   * (said beside it), with the server's interval when it matters; release angle and height. */
  private renderResult(): void {
    const shown = this.shown;
    const unit = speedUnit();
    el(this.root, "unit-toggle").textContent = unit === "mps" ? "km/h" : "m/s";
    el(this.root, "unit-toggle").setAttribute("aria-label", `Show speeds in ${unit === "mps" ? "km/h" : "m/s"}`);
    if (!shown) return;
    const peak = el(this.root, "peak-speed");
    const server = shown.server;
    const mps = server ? server.peak_speed_mps : shown.devicePeak_mps;
    peak.textContent = formatSpeed(mps, unit); // i23 hook: the range in words beside it
    renderSpeedWords(this.root, mps, server as SpeedInterval | null, unit); // i23 hook
    peak.dataset.value = String(mps ?? "");
    peak.dataset.source = server ? "server" : "device";
    peak.dataset.deviceValue = String(shown.devicePeak_mps ?? "");
    el(this.root, "peak-source").textContent = server
      ? "· server, from the raw data"
      : shown.kind === "legacy"
        ? "· thesis device"
        : "· device, until uploaded";
    const fromPath = shown.path ? releaseFromPath(shown.path) : null;
    const angle = server ? server.release_angle_deg : (fromPath?.angle_deg ?? null);
    const height = server ? server.release_height_m : (fromPath?.height_above_start_m ?? null);
    el(this.root, "release-angle").textContent = fmt(angle, 1, "°");
    const words = releaseHeightWords(height, this.chosenAthlete()?.standing_wrist_height_m ?? null);
    const heightCell = el(this.root, "release-height");
    heightCell.textContent = words.text;
    heightCell.title = words.detail ?? "measured from where the hand was still before the throw";
    heightCell.dataset.value = String(words.value_m ?? "");
  }

  private chosenAthlete(): AthletePublic | undefined {
    const id = Number(el<HTMLSelectElement>(this.root, "athlete").value);
    return this.athletes.find((a) => a.id === id);
  }

  private renderFlags(messages: string[]): void {
    const list = el(this.root, "flags");
    list.replaceChildren(
      ...(messages.length ? messages : ["no problems found in the data"]).map((m) => {
        const li = document.createElement("li");
        li.textContent = m;
        return li;
      }),
    );
  }

  private async fillAthletes(): Promise<void> {
    const select = el<HTMLSelectElement>(this.root, "athlete");
    const hint = el(this.root, "login-hint");
    hint.hidden = this.ctx.user !== null;
    select.disabled = this.ctx.user === null;
    if (!this.ctx.user) {
      select.replaceChildren();
      return;
    }
    const [{ athletes, offline }, { sessions }] = await Promise.all([loadAthletes(this.ctx.db), loadSessions(this.ctx.db)]);
    this.athletes = athletes;
    this.sessions = sessions;
    // keep the choice on screen; else the last athlete saved for on this phone; else oneself
    const chosen = select.value || String(lastChoice().athleteId ?? "");
    const known = athletes.some((a) => String(a.id) === chosen);
    select.replaceChildren(
      ...athletes.map((a) => {
        const option = document.createElement("option");
        option.value = String(a.id);
        option.textContent = a.name;
        option.selected = known ? String(a.id) === chosen : a.user_id === this.ctx.user?.id;
        return option;
      }),
    );
    this.fillSessions();
    if (offline) el(this.root, "athletes-offline").hidden = false;
    const lastKg = localStorage.getItem("moladis.implement_kg");
    if (lastKg) el<HTMLInputElement>(this.root, "implement").value = lastKg;
  }

  /** The chosen athlete's squad's sessions, newest first; the last one used stays chosen. */
  private fillSessions(): void {
    const select = el<HTMLSelectElement>(this.root, "session");
    const squad = this.chosenAthlete()?.squad_id;
    const previous = select.value || String(lastChoice().sessionId ?? "");
    const options = [["", "— none —"], ...this.sessions.filter((x) => x.squad_id === squad).map((x) => [String(x.id), sessionLabel(x, this.sessions)]) /* i23: no two alike */, ["new", "+ new session today"]];
    select.replaceChildren(
      ...options.map(([value, text]) => {
        const option = document.createElement("option");
        option.value = value!;
        option.textContent = text!;
        option.selected = value === previous;
        return option;
      }),
    );
    this.sessionChanged();
  }

  private sessionChanged(): void {
    el(this.root, "new-session").hidden = el<HTMLSelectElement>(this.root, "session").value !== "new";
  }

  /** The session the throw goes to: the chosen one, or a new one made now (online only). */
  private async chosenSessionId(athlete: AthletePublic | undefined, place: string): Promise<number | null> {
    const select = el<HTMLSelectElement>(this.root, "session");
    if (select.value === "") return null;
    if (select.value !== "new") return Number(select.value);
    if (!athlete) throw new Error("choose an athlete before making a session");
    let created: SessionPublic;
    try {
      created = await createSession(this.ctx.db, athlete.squad_id, place);
    } catch (error) {
      throw new Error(`a new session needs the server (${(error as Error).message}): choose an existing session or none, the throw can go in a session later`);
    }
    this.sessions = [created, ...this.sessions];
    select.value = ""; // fillSessions picks it up as the last one used
    rememberChoice(athlete.id, created.id);
    this.fillSessions();
    return created.id;
  }

  /** `shown`: the throw to save; the previous one when the next has started arriving (it is no
   * longer on screen, and must not come back there when its upload answers). */
  private async save(next = false, shown: ShownThrow | null = this.shown): Promise<void> {
    if (!shown || shown.kind !== "moladis") throw new Error("nothing to save: receive a throw first");
    const draft = await getThrow(this.ctx.db, shown.id);
    if (!draft) throw new Error(`the capture ${shown.id} is no longer on this phone`);
    if (draft.status !== "draft") throw new Error("this throw is already saved");
    const form = el<HTMLFormElement>(this.root, "save-form");
    const data = new FormData(form);
    const select = el<HTMLSelectElement>(this.root, "athlete");
    const athlete_id = Number(data.get("athlete"));
    if (!Number.isInteger(athlete_id) || athlete_id <= 0) throw new Error("choose an athlete");
    const implement_kg = Number(data.get("implement"));
    const distance = String(data.get("distance") ?? "").trim();
    const session_id = await this.chosenSessionId(this.chosenAthlete(), String(data.get("new_session_place") ?? "").trim());
    localStorage.setItem("moladis.implement_kg", String(implement_kg));
    rememberChoice(athlete_id, session_id);
    this.setSaveDisabled(true);
    await this.ctx.queue.enqueue({
      id: draft.id,
      created_ms: draft.created_ms,
      capture_log: draft.capture_log,
      device_peak_speed_mps: draft.device_peak_speed_mps,
      athlete_id,
      athlete_name: select.selectedOptions[0]?.textContent ?? "",
      session_id,
      implement_kg,
      measured_distance_m: distance === "" ? null : Number(distance),
      notes: String(data.get("notes") ?? ""),
    });
    el(this.root, "save-result").textContent = "Saved on this phone. It uploads by itself when the server can be reached.";
    form.querySelector<HTMLInputElement>("input[name=distance]")!.value = "";
    form.querySelector<HTMLTextAreaElement>("textarea[name=notes]")!.value = "";
    if (next || shown !== this.shown) this.watchSavedAway(shown.id); // i23 hook
    if (next) this.readyForNext();
  }

  /** i23 hook: the previous-throw line waits for this throw's upload to answer. */
  private watchSavedAway(id: string): void {
    this.savedAway = id;
    const line = el(this.root, "previous-server");
    line.textContent = "";
    delete line.dataset.throwId;
  }

  private async showSavedAway(rows: readonly StoredThrow[]): Promise<void> {
    const id = this.savedAway;
    const row = id ? rows.find((r) => r.id === id) : undefined;
    if (!id || !row || (row.status !== "uploaded" && row.status !== "rejected")) return;
    this.savedAway = null;
    const line = el(this.root, "previous-server");
    if (row.status === "rejected") {
      line.textContent = previousRefusedWords(row.athlete_name, row.last_error ?? "no reason given");
      return;
    }
    const detail: ThrowDetail = await call(api.GET("/api/throws/{throw_id}", { params: { path: { throw_id: id } } }));
    line.textContent = previousServerWords(row.athlete_name, detail);
    line.dataset.throwId = id;
    line.dataset.value = String(detail.peak_speed_mps);
  }

  /** i23 hook: the throw on screen before the next arrives: saved with the form as it stands,
   * when it can be, else kept on this phone (its draft is on disk since it arrived). */
  private async previousOut(): Promise<PreviousOutcome> {
    const shown = this.shown;
    this.shown = null;
    delete this.root.dataset.serverShown;
    if (!shown || shown.kind !== "moladis") return { kind: "none" };
    const draft = await getThrow(this.ctx.db, shown.id);
    if (!draft || draft.status !== "draft") return { kind: "none" }; // saved already
    if (!this.ctx.user) return { kind: "kept", reason: "not logged in" };
    const athlete = this.chosenAthlete();
    if (!athlete) return { kind: "kept", reason: "no athlete chosen" };
    try {
      await this.save(false, shown);
      return { kind: "saved", athlete: athlete.name };
    } catch (error) {
      return { kind: "kept", reason: (error as Error).message };
    }
  }

  /** "Save & next": the result folds away and Start capture is under the thumb again. */
  private readyForNext(): void {
    this.shown = null;
    el(this.root, "throw").hidden = true;
    delete this.root.dataset.serverShown;
    window.scrollTo({ top: 0 });
    this.onReadyForNext();
  }

  /** After the upload: the server's own numbers and flags replace the device's. */
  private async showServerResult(record: StoredThrow): Promise<void> {
    if (this.shown?.id !== record.id || this.root.dataset.serverShown === record.id) return;
    this.root.dataset.serverShown = record.id;
    const detail: ThrowDetail = await call(api.GET("/api/throws/{throw_id}", { params: { path: { throw_id: record.id } } }));
    if (this.shown?.id !== record.id) return;
    this.shown.server = detail;
    this.renderResult();
    if (this.shown.path) {
      withReleaseRange(detail, this.shown.path); // i23 hook: the server's range as a band on the chart
      this.view?.redrawChart();
    }
    this.renderFlags(detail.flag_messages.map((f) => f.message));
    if (!this.shown.path && this.view) {
      // the device sent no trajectory: draw the server's
      el(this.root, "throw-view").hidden = false;
      this.view.show(pathFromServer(detail.server_trajectory, { peak_time_s: detail.peak_time_s, release_height_m: detail.release_height_m, wrist_height_m: this.chosenAthlete()?.standing_wrist_height_m ?? null }, "server"));
    }
    const link = el<HTMLAnchorElement>(this.root, "detail-link");
    link.href = `/throws/${record.id}`;
    link.hidden = false;
  }

  async renderLocalThrows(): Promise<void> {
    const rows = (await allThrows(this.ctx.db)).slice(0, 12);
    const list = el(this.root, "local");
    el(this.root, "local-section").hidden = rows.length === 0;
    renderLocalThrows(list, rows, {
      open: (id) => void this.guard(() => this.openDraft(id)),
      discard: (id) => {
        if (confirm("Discard this capture? It is not on the device any more.")) void deleteThrow(this.ctx.db, id).then(() => this.renderLocalThrows());
      },
    });
    if (this.ctx.user) renderQuickDistances(el(this.root, "quick-distance"), rows); // i23 hook
    void this.guard(() => this.showSavedAway(rows)); // i23 hook
    const current = rows.find((r) => r.id === this.shown?.id);
    if (current?.status === "uploaded") void this.guard(() => this.showServerResult(current));
    if (current?.status === "rejected") el(this.root, "save-result").textContent = `The server refused this throw: ${current.last_error ?? ""}`;
  }

  private async openDraft(id: string): Promise<void> {
    const draft = await getThrow(this.ctx.db, id);
    if (!draft) return;
    const session = decodeCaptureLog(draft.capture_log);
    await this.showThrow({ id, kind: "moladis", path: pathFromSession(session), devicePeak_mps: null, server: null }, qualityNotes(session).map((n) => n.message));
  }
}

// The capture page: connect, watch the device, receive a throw, see it, save it.
import { api, call, type ThrowDetail } from "../api/client";
import type { AppContext } from "../app/context";
import { el, escapeHtml, fmt } from "../app/dom";
import { hardwareRows } from "./device-hardware";
import { releaseHeightWords } from "../app/height-words";
import { formatSpeed, setSpeedUnit, speedUnit, type SpeedInterval } from "../app/speed-format";
import { renderSpeedWords } from "../capture/speed-words-view"; // i23 hook
import { renderQuickDistances } from "../capture/quick-distance"; // i23 hook
import { createSession, lastChoice, loadSessions, rememberChoice, sessionLabel, type SessionPublic } from "../app/training-sessions";
import { releaseFromPath } from "../capture/release";
import type { Page } from "../app/router";
import { loadAthletes } from "../app/session";
import type { AthletePublic } from "../api/client";
import { qualityNotes } from "../capture/quality";
import { pathFromLegacy, pathFromServer, pathFromSession, peakSpeed_mps } from "../capture/session-path";
import { CaptureTransfer, type TransferProgress } from "../capture/transfer";
import { bluetoothAvailable, detectKind, NO_BLUETOOTH_MESSAGE, requestDevice } from "../device/choose-device";
import { DeviceError, describeError } from "../device/device-error";
import { LegacyLink, legacyCaptureLog } from "../device/legacy-link";
import { MoladisLink } from "../device/moladis-link";
import { SimulatedDevice } from "../device/simulated-device";
import { loadSimulatedLogs } from "../capture/simulated-captures"; // i23 hook
import { clearResult, resultArrived, startAllowed, type PreviousOutcome } from "../capture/one-throw"; // i23 hook
import { decodeCaptureLog, decodeLegacyLog, type Status } from "../frame-spec";
import type { PathData } from "../scene/path-data";
import { allThrows, deleteThrow, getThrow, saveDraft, type StoredThrow } from "../storage/throw-db";
import { renderLocalThrows } from "../views/local-throws";
import { STATE_WORDS, TEMPLATE } from "./capture-template";
import "./capture.css";
import { ThrowView } from "../views/throw-view";

export const SIMULATED_LOG_URL = "/sim/demo-capture.log";
const LEGACY_IDLE_MS = 1500; // the thesis device has no end marker: quiet means done

/** Timings the browser tests read (reported in web/README.md, not asserted). */
interface Metrics {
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

interface ShownThrow {
  id: string;
  kind: "moladis" | "legacy";
  path: PathData | null;
  devicePeak_mps: number | null;
  /** The server's result once uploaded: its numbers replace the device's on screen. */
  server: ThrowDetail | null;
}

const BT_NOTICE_READ_KEY = "moladis.bt_notice_read";

/** One capture page for the life of the tab: leaving it (to look at the history between
 * throws) detaches its markup but keeps the device connected and any transfer running. */
let kept: { root: HTMLElement; controller: CapturePage } | null = null;

export function page(ctx: AppContext): Page {
  return {
    mount(container) {
      if (!kept) {
        const root = document.createElement("div");
        root.className = "page";
        root.innerHTML = TEMPLATE;
        kept = { root, controller: new CapturePage(root, ctx) };
      }
      container.append(kept.root);
      kept.controller.shownAgain();
      const root = kept.root;
      return () => root.remove();
    },
  };
}

class CapturePage {
  private link: MoladisLink | null = null;
  private legacy: LegacyLink | null = null;
  private sim: SimulatedDevice | null = null;
  private transfer: CaptureTransfer | null = null;
  private view: ThrowView | null = null;
  private shown: ShownThrow | null = null;
  private status: Status | null = null;
  private legacyValues: Uint8Array[] = [];
  private legacyTimer: ReturnType<typeof setTimeout> | null = null;
  /** Listeners on the current link, removed when it is replaced. */
  private readonly linkOffs: (() => void)[] = [];
  private athletes: AthletePublic[] = [];
  private sessions: SessionPublic[] = [];
  /** i23 hook: a Start tap sent, its status not back yet (a double tap must not make two captures). */
  private startPending = false;

  constructor(
    private readonly root: HTMLElement,
    private readonly ctx: AppContext,
  ) {
    const btNotice = el<HTMLDetailsElement>(root, "bt-missing");
    if (!bluetoothAvailable()) {
      btNotice.hidden = false;
      el(root, "bt-text").textContent = NO_BLUETOOTH_MESSAGE;
      // Open until read once; then one line, unfolded with a tap.
      btNotice.open = localStorage.getItem(BT_NOTICE_READ_KEY) !== "1";
      el<HTMLButtonElement>(root, "connect").disabled = true;
    }
    el(root, "bt-read").addEventListener("click", () => {
      localStorage.setItem(BT_NOTICE_READ_KEY, "1");
      btNotice.open = false;
    });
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
    el(root, "connect").addEventListener("click", () => void this.guard(() => this.connectReal()));
    el(root, "simulate").addEventListener("click", () => void this.guard(() => this.connectSimulated()));
    el(root, "start-capture").addEventListener("click", () => void this.guard(() => this.startCapture())); // i23 hook
    el(root, "download").addEventListener("click", () => void this.guard(() => this.runTransfer()));
    el(root, "disconnect").addEventListener("click", () => this.disconnect());
    el<HTMLFormElement>(root, "save-form").addEventListener("submit", (event) => {
      event.preventDefault();
      const next = (event as SubmitEvent).submitter?.dataset.role === "save-next";
      void this.guard(() => this.save(next));
    });
    ctx.queue.subscribe(() => void this.renderLocalThrows()); // for the life of the tab, like the page
  }

  /** Back on screen: the login may have changed, and uploads may have finished meanwhile. */
  shownAgain(): void {
    void this.fillAthletes();
    void this.renderLocalThrows();
  }


  // ---- connecting -------------------------------------------------------------------------

  private async connectReal(): Promise<void> {
    this.disconnect();
    this.setDeviceLine("Choose the device in the browser's list…");
    const device = await requestDevice();
    const kind = await detectKind(device);
    if (kind === "legacy") return this.setupLegacy(new LegacyLink(device));
    return this.setupMoladis(new MoladisLink(device));
  }

  private async connectSimulated(): Promise<void> {
    this.disconnect();
    this.sim = new SimulatedDevice(await loadSimulatedLogs()); // i23 hook: four different throws (capture/simulated-captures.ts)
    await this.setupMoladis(new MoladisLink(this.sim));
  }

  private async setupMoladis(link: MoladisLink): Promise<void> {
    this.link = link;
    await link.connect();
    this.linkOffs.push(
      link.on("status", (status) => this.onStatus(status)),
      link.on("error", (error) => this.showError(error.message)),
      link.on("disconnected", () => {
        if (!this.transfer) this.setDeviceLine(`${link.name}: disconnected`);
      }),
    );
    const [info, battery] = [await link.readInfo(), await link.readBattery_pct()];
    await link.send({ op: "set_time", unix_ms: BigInt(Date.now()) }); // so captures carry wall-clock time
    el(this.root, "device-info").textContent = [info.manufacturer, info.model, battery === null ? null : `battery ${battery} %`].filter(Boolean).join(" · ");
    this.root.querySelector<HTMLElement>("[data-role=device-panel]")!.dataset.connected = "moladis";
    this.onStatus(await link.readStatus());
  }

  private async setupLegacy(link: LegacyLink): Promise<void> {
    this.legacy = link;
    await link.connect();
    this.root.querySelector<HTMLElement>("[data-role=device-panel]")!.dataset.connected = "legacy";
    this.setDeviceLine(`${link.name} (thesis device): connected — throw, and the path appears when it stops sending`);
    this.linkOffs.push(
      link.on("data", (value) => {
        this.legacyValues.push(value);
        this.renderLegacyProgress();
        if (this.legacyTimer) clearTimeout(this.legacyTimer);
        this.legacyTimer = setTimeout(() => void this.guard(() => this.finishLegacy()), LEGACY_IDLE_MS);
      }),
      link.on("disconnected", () => this.setDeviceLine(`${link.name}: disconnected`)),
    );
  }

  private disconnect(): void {
    for (const off of this.linkOffs.splice(0)) off();
    this.link?.disconnect();
    this.legacy?.disconnect();
    this.sim?.dispose();
    this.link = null;
    this.legacy = null;
    this.sim = null;
    if (this.legacyTimer) clearTimeout(this.legacyTimer);
    const panel = this.root.querySelector<HTMLElement>("[data-role=device-panel]");
    if (panel) delete panel.dataset.connected;
  }

  private requireLink(): MoladisLink {
    if (!this.link) throw new DeviceError("disconnected", "Connect a device first.");
    return this.link;
  }

  // ---- status and transfer ----------------------------------------------------------------

  private onStatus(status: Status): void {
    this.status = status;
    const name = this.link?.name ?? "device";
    this.setDeviceLine(`${name}: ${STATE_WORDS[status.state]}`);
    el(this.root, "status").innerHTML = `
      <dt>State</dt><dd data-role="state">${status.state}</dd>
      <dt>Battery</dt><dd>${status.battery_pct === 255 ? "unknown" : `${status.battery_pct} %`}</dd>
      <dt>Firmware</dt><dd>${escapeHtml(status.firmware)}</dd>
      <dt>MTU</dt><dd data-role="mtu">${status.mtu}</dd>
      <dt>Captures held</dt><dd data-role="held">${status.captures_held}</dd>${hardwareRows(status)}
      ${status.last_peak_speed_cmps !== 0xffff ? `<dt>Newest capture</dt><dd>peak ${formatSpeed(status.last_peak_speed_cmps / 100)} (device)</dd>` : ""}
      ${status.last_result !== "ok" ? `<dt>Last command</dt><dd>${status.last_result.replace(/_/g, " ")}</dd>` : ""}`;
    el<HTMLButtonElement>(this.root, "download").disabled = status.captures_held === 0 || this.transfer !== null;
    this.startPending = false; // i23 hook: the device answered; its state decides from here
    this.updateStart();
    // A throw on the device comes to the phone at once: the coach sees it seconds after it ends.
    if (status.captures_held > 0 && status.state === "ready" && !this.transfer) void this.guard(() => this.runTransfer());
  }

  private async runTransfer(): Promise<void> {
    const link = this.requireLink();
    if (this.transfer) return;
    const transfer: CaptureTransfer = new CaptureTransfer(link, {
      beforeAck: async (log, session) => {
        const id = crypto.randomUUID();
        const path = pathFromSession(session);
        // Draw first (it renders on the next frame), store while it draws, ACK once stored.
        window.moladisMetrics = { lastNotification_ms: transfer.lastNotificationAt_ms, verified_ms: performance.now(), viewReady_ms: 0, pathDrawn_ms: 0, transfer: transfer.progress() };
        void this.showThrow({ id, kind: "moladis", path, devicePeak_mps: null, server: null }, qualityNotes(session).map((n) => n.message));
        this.setSaveDisabled(true); // until the draft is on disk
        await saveDraft(this.ctx.db, { id, created_ms: Date.now(), capture_log: log, device_peak_speed_mps: path ? peakSpeed_mps(path) : null });
        this.setSaveDisabled(false);
      },
    });
    this.transfer = transfer;
    this.updateStart(); // i23 hook
    if (this.shown) clearResult(this.root, await this.previousOut()); // i23 hook: one throw at a time
    if (!this.shown) {
      // Nothing on screen yet: lay out the 3D view and compile its shaders while the data
      // arrives, so the throw draws quickly once it is in.
      const section = el(this.root, "throw");
      section.hidden = false;
      section.dataset.waiting = "true";
      this.view ??= new ThrowView(el(this.root, "throw-view"), { chartHost: el(this.root, "chart-host") });
      this.view.warmUp();
    }
    el<HTMLButtonElement>(this.root, "download").disabled = true;
    const notes = el(this.root, "notes");
    notes.replaceChildren();
    el(this.root, "transfer").hidden = false;
    // The transfer's numbers are one line; a tap on it shows them.
    el<HTMLDetailsElement>(this.root, "transfer").open = false;
    let frame = 0;
    const offs = [
      transfer.on("progress", (p) => {
        if (!frame) frame = requestAnimationFrame(() => ((frame = 0), this.renderProgress(p)));
      }),
      transfer.on("phase", (phase) => {
        el(this.root, "phase").textContent = phase;
      }),
      transfer.on("note", (note) => {
        const li = document.createElement("li");
        li.textContent = note;
        notes.append(li);
      }),
    ];
    try {
      const result = await transfer.run();
      this.renderProgress(result.progress);
      void this.renderLocalThrows();
    } finally {
      offs.forEach((off) => off());
      this.transfer = null;
      this.updateStart(); // i23 hook
      if (this.link && this.status) el<HTMLButtonElement>(this.root, "download").disabled = this.status.captures_held === 0;
    }
  }

  private renderProgress(p: TransferProgress): void {
    const bar = el<HTMLProgressElement>(this.root, "progress");
    const total = p.expectedNotifications ?? 0;
    bar.max = Math.max(1, total);
    bar.value = p.notificationsReceived;
    el(this.root, "progress-text").textContent =
      `${p.samplesDecoded}${p.sampleCount ? ` / ${p.sampleCount}` : ""} samples · ${p.notificationsReceived}${total ? ` / ${total}` : ""} notifications · ` +
      `${fmt(p.rate_kBps, 1)} kB/s · ${Math.round(p.samplesPerSecond)} samples/s` +
      (p.resentRequested ? ` · ${p.resentRequested} asked again` : "") +
      (p.reconnects ? ` · ${p.reconnects} reconnection${p.reconnects > 1 ? "s" : ""}` : "");
  }

  private renderLegacyProgress(): void {
    el(this.root, "transfer").hidden = false;
    el(this.root, "phase").textContent = "receiving (thesis device)";
    el(this.root, "progress-text").textContent = `${this.legacyValues.length} samples`;
  }

  private async finishLegacy(): Promise<void> {
    const log = legacyCaptureLog(this.legacyValues);
    this.legacyValues = [];
    const legacy = decodeLegacyLog(log); // a malformed frame (the thesis's -12.34 overflow) throws with its offset
    await this.showThrow({ id: crypto.randomUUID(), kind: "legacy", path: pathFromLegacy(legacy), devicePeak_mps: null, server: null }, [
      "thesis device: positions and speed as the device computed them; no raw sensor data, so this throw cannot be uploaded or reprocessed",
    ]);
  }

  // ---- the throw ----------------------------------------------------------------------------

  private async showThrow(shown: ShownThrow, notes: string[]): Promise<void> {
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

  private setSaveDisabled(disabled: boolean): void {
    el<HTMLButtonElement>(this.root, "save-button").disabled = disabled;
    el<HTMLButtonElement>(this.root, "save-next").disabled = disabled;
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

  private async save(next = false): Promise<void> {
    const shown = this.shown;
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
    if (next) this.readyForNext();
  }

  /** "Save & next": the result folds away and Start capture is under the thumb again. */
  private readyForNext(): void {
    this.shown = null;
    el(this.root, "throw").hidden = true;
    delete this.root.dataset.serverShown;
    window.scrollTo({ top: 0 });
    const start = el<HTMLButtonElement>(this.root, "start-capture");
    if (this.link) start.focus();
    this.setDeviceLine(this.link ? `${this.link.name}: saved — ${STATE_WORDS[this.status?.state ?? "idle"]}` : "Saved. Connect a device for the next throw.");
  }

  /** After the upload: the server's own numbers and flags replace the device's. */
  private async showServerResult(record: StoredThrow): Promise<void> {
    if (this.shown?.id !== record.id || this.root.dataset.serverShown === record.id) return;
    this.root.dataset.serverShown = record.id;
    const detail: ThrowDetail = await call(api.GET("/api/throws/{throw_id}", { params: { path: { throw_id: record.id } } }));
    if (this.shown?.id !== record.id) return;
    this.shown.server = detail;
    this.renderResult();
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

  private async renderLocalThrows(): Promise<void> {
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

  // ---- i23 hooks: one throw at a time (logic in capture/one-throw.ts) ---------------------------

  private async startCapture(): Promise<void> {
    if (!startAllowed(this.status?.state ?? null, this.transfer !== null, this.startPending)) return;
    this.startPending = true;
    this.updateStart();
    try {
      await this.requireLink().send({ op: "start_capture" });
    } catch (error) {
      this.startPending = false;
      this.updateStart();
      throw error;
    }
  }

  private updateStart(): void {
    el<HTMLButtonElement>(this.root, "start-capture").disabled = !startAllowed(this.status?.state ?? null, this.transfer !== null, this.startPending);
  }

  /** The throw on screen before the next arrives: saved with the form as it stands, when it
   * can be, else kept on this phone (its draft is on disk since it arrived). */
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
    this.shown = shown;
    try {
      await this.save(false);
      return { kind: "saved", athlete: athlete.name };
    } catch (error) {
      return { kind: "kept", reason: (error as Error).message };
    } finally {
      this.shown = null;
    }
  }

  // ---- helpers --------------------------------------------------------------------------------

  private setDeviceLine(text: string): void {
    el(this.root, "device-line").textContent = text;
  }

  private showError(message: string): void {
    const box = el(this.root, "error");
    box.hidden = false;
    box.textContent = message;
  }

  private async guard(fn: () => Promise<unknown>): Promise<void> {
    el(this.root, "error").hidden = true;
    try {
      await fn();
    } catch (error) {
      if (error instanceof DeviceError && error.code === "cancelled") {
        this.setDeviceLine("No device chosen.");
        return;
      }
      this.showError(describeError(error));
    }
  }
}

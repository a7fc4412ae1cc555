// The capture page: connect, watch the device, receive a throw, see it, save it.
import { api, call, type ThrowDetail } from "../api/client";
import type { AppContext } from "../app/context";
import { el, escapeHtml, fmt } from "../app/dom";
import type { Page } from "../app/router";
import { loadAthletes } from "../app/session";
import { qualityNotes } from "../capture/quality";
import { pathFromLegacy, pathFromServer, pathFromSession, peakSpeed_mps } from "../capture/session-path";
import { CaptureTransfer, type TransferProgress } from "../capture/transfer";
import { bluetoothAvailable, detectKind, NO_BLUETOOTH_MESSAGE, requestDevice } from "../device/choose-device";
import { DeviceError, describeError } from "../device/device-error";
import { LegacyLink, legacyCaptureLog } from "../device/legacy-link";
import { MoladisLink } from "../device/moladis-link";
import { SimulatedDevice } from "../device/simulated-device";
import { decodeCaptureLog, decodeLegacyLog, type Status } from "../frame-spec";
import type { PathData } from "../scene/path-data";
import { allThrows, deleteThrow, getThrow, saveDraft, type StoredThrow } from "../storage/throw-db";
import { renderLocalThrows } from "../views/local-throws";
import { STATE_WORDS, TEMPLATE } from "./capture-template";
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
}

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

  constructor(
    private readonly root: HTMLElement,
    private readonly ctx: AppContext,
  ) {
    const btNotice = el(root, "bt-missing");
    if (!bluetoothAvailable()) {
      btNotice.hidden = false;
      btNotice.textContent = NO_BLUETOOTH_MESSAGE;
      el<HTMLButtonElement>(root, "connect").disabled = true;
    }
    el(root, "connect").addEventListener("click", () => void this.guard(() => this.connectReal()));
    el(root, "simulate").addEventListener("click", () => void this.guard(() => this.connectSimulated()));
    el(root, "start-capture").addEventListener("click", () => void this.guard(() => this.requireLink().send({ op: "start_capture" })));
    el(root, "download").addEventListener("click", () => void this.guard(() => this.runTransfer()));
    el(root, "disconnect").addEventListener("click", () => this.disconnect());
    el<HTMLFormElement>(root, "save-form").addEventListener("submit", (event) => {
      event.preventDefault();
      void this.guard(() => this.save());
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
    const response = await fetch(SIMULATED_LOG_URL);
    if (!response.ok) throw new Error(`the bundled capture ${SIMULATED_LOG_URL} did not load: HTTP ${response.status}`);
    this.sim = new SimulatedDevice(new Uint8Array(await response.arrayBuffer()));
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
      <dt>Captures held</dt><dd data-role="held">${status.captures_held}</dd>
      ${status.last_peak_speed_cmps !== 0xffff ? `<dt>Newest capture</dt><dd>peak ${(status.last_peak_speed_cmps / 100).toFixed(2)} m/s (device)</dd>` : ""}
      ${status.last_result !== "ok" ? `<dt>Last command</dt><dd>${status.last_result.replace(/_/g, " ")}</dd>` : ""}`;
    el<HTMLButtonElement>(this.root, "download").disabled = status.captures_held === 0 || this.transfer !== null;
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
        void this.showThrow({ id, kind: "moladis", path, devicePeak_mps: null }, qualityNotes(session).map((n) => n.message));
        const saveButton = el<HTMLButtonElement>(this.root, "save-button");
        saveButton.disabled = true; // until the draft is on disk
        await saveDraft(this.ctx.db, { id, created_ms: Date.now(), capture_log: log, device_peak_speed_mps: path ? peakSpeed_mps(path) : null });
        saveButton.disabled = false;
      },
    });
    this.transfer = transfer;
    if (!this.shown) {
      // Nothing on screen yet: lay out the 3D view and compile its shaders while the data
      // arrives, so the throw draws quickly once it is in.
      const section = el(this.root, "throw");
      section.hidden = false;
      section.dataset.waiting = "true";
      this.view ??= new ThrowView(el(this.root, "throw-view"));
      this.view.warmUp();
    }
    el<HTMLButtonElement>(this.root, "download").disabled = true;
    const notes = el(this.root, "notes");
    notes.replaceChildren();
    el(this.root, "transfer").hidden = false;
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
    await this.showThrow({ id: crypto.randomUUID(), kind: "legacy", path: pathFromLegacy(legacy), devicePeak_mps: null }, [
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
    this.view ??= new ThrowView(el(this.root, "throw-view"));
    el(this.root, "throw-view").hidden = shown.path === null; // no device trajectory: wait for the server's
    if (shown.path) {
      const off = this.view.pathView?.onRender(() => {
        off?.();
        if (window.moladisMetrics) window.moladisMetrics.pathDrawn_ms = performance.now();
      });
      this.view.show(shown.path);
      if (window.moladisMetrics && !window.moladisMetrics.viewReady_ms) window.moladisMetrics.viewReady_ms = performance.now();
    }
    el(this.root, "device-peak").textContent = fmt(shown.devicePeak_mps, 2, "m/s");
    el(this.root, "device-peak").dataset.value = String(shown.devicePeak_mps ?? "");
    delete el(this.root, "server-peak").dataset.value;
    el(this.root, "server-peak").textContent = "not uploaded yet";
    this.renderFlags(notes);
    el(this.root, "save").hidden = shown.kind !== "moladis";
    el(this.root, "save-result").textContent = "";
    el<HTMLButtonElement>(this.root, "save-button").disabled = false;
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
    const { athletes, offline } = await loadAthletes(this.ctx.db);
    const chosen = select.value; // keep the coach's choice when the page is shown again
    select.replaceChildren(
      ...athletes.map((a) => {
        const option = document.createElement("option");
        option.value = String(a.id);
        option.textContent = a.name;
        option.selected = chosen ? String(a.id) === chosen : a.user_id === this.ctx.user?.id;
        return option;
      }),
    );
    if (offline) el(this.root, "athletes-offline").hidden = false;
    const lastKg = localStorage.getItem("moladis.implement_kg");
    if (lastKg) el<HTMLInputElement>(this.root, "implement").value = lastKg;
  }

  private async save(): Promise<void> {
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
    localStorage.setItem("moladis.implement_kg", String(implement_kg));
    el<HTMLButtonElement>(this.root, "save-button").disabled = true;
    await this.ctx.queue.enqueue({
      id: draft.id,
      created_ms: draft.created_ms,
      capture_log: draft.capture_log,
      device_peak_speed_mps: draft.device_peak_speed_mps,
      athlete_id,
      athlete_name: select.selectedOptions[0]?.textContent ?? "",
      session_id: null,
      implement_kg,
      measured_distance_m: distance === "" ? null : Number(distance),
      notes: String(data.get("notes") ?? ""),
    });
    el(this.root, "save-result").textContent = "Saved on this phone. It uploads by itself when the server can be reached.";
  }

  /** After the upload: the server's own numbers and flags replace the device's. */
  private async showServerResult(record: StoredThrow): Promise<void> {
    if (this.shown?.id !== record.id || this.root.dataset.serverShown === record.id) return;
    this.root.dataset.serverShown = record.id;
    const detail: ThrowDetail = await call(api.GET("/api/throws/{throw_id}", { params: { path: { throw_id: record.id } } }));
    if (this.shown?.id !== record.id) return;
    el(this.root, "server-peak").textContent = fmt(detail.peak_speed_mps, 2, "m/s");
    el(this.root, "server-peak").dataset.value = String(detail.peak_speed_mps);
    this.renderFlags(detail.flag_messages.map((f) => f.message));
    if (!this.shown.path && this.view) {
      // the device sent no trajectory: draw the server's
      el(this.root, "throw-view").hidden = false;
      this.view.show(pathFromServer(detail.server_trajectory, { peak_time_s: detail.peak_time_s, release_height_m: detail.release_height_m }, "server"));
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
    const current = rows.find((r) => r.id === this.shown?.id);
    if (current?.status === "uploaded") void this.guard(() => this.showServerResult(current));
    if (current?.status === "rejected") el(this.root, "save-result").textContent = `The server refused this throw: ${current.last_error ?? ""}`;
  }

  private async openDraft(id: string): Promise<void> {
    const draft = await getThrow(this.ctx.db, id);
    if (!draft) return;
    const session = decodeCaptureLog(draft.capture_log);
    await this.showThrow({ id, kind: "moladis", path: pathFromSession(session), devicePeak_mps: null }, qualityNotes(session).map((n) => n.message));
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

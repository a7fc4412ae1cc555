// The device panel of the capture page: what the connection is doing, the device's status,
// the transfer's progress and any error in the coach's words. It only renders what the
// controller tells it (capture/capture-controller.ts); it never touches Bluetooth.
import { formatSpeed } from "../../app/speed-format"; // i23: every speed through one formatter
import { el, escapeHtml, fmt } from "../../app/dom";
import type { ConnectionState } from "../../device/connection";
import { coachMessage } from "../../device/coach-words";
import { bluetoothAvailable, noBluetoothMessage } from "../../device/choose-device";
import type { DeviceInfo } from "../../device/moladis-link";
import type { Status } from "../../frame-spec";
import type { CaptureTransfer, TransferProgress } from "../../capture/transfer";
import type { DeviceKind } from "../../capture/capture-controller";
import { hardwareRows } from "../device-hardware";
import { STATE_WORDS } from "../capture-template";

const BT_NOTICE_READ_KEY = "moladis.bt_notice_read";

/** The connection's state as the coach reads it on the device line. */
export function connectionWords(state: ConnectionState, name: string | null, status: Status | null): string {
  const who = name ?? "the wristband";
  switch (state) {
    case "idle":
      return "No device connected.";
    case "connecting":
      return `Connecting to ${who}…`;
    case "ready":
      return `${who}: ${STATE_WORDS[status?.state ?? "idle"]}`;
    case "transferring":
      return `${who}: sending the throw`;
    case "reconnecting":
      return `${who}: out of reach, reconnecting…`;
    case "lost":
      return `${who}: not answering. Move closer and press Reconnect; your throws stay on the wristband.`;
  }
}

export class DevicePanel {
  private readonly panel: HTMLElement;
  private state: ConnectionState = "idle";
  private name: string | null = null;
  private kind: DeviceKind | null = null;
  private status: Status | null = null;
  private transferRunning = false;

  constructor(private readonly root: HTMLElement) {
    this.panel = root.querySelector<HTMLElement>("[data-role=device-panel]")!;
    this.panel.dataset.connection = "idle";
    const notice = el<HTMLDetailsElement>(root, "bt-missing");
    if (!bluetoothAvailable()) {
      notice.hidden = false;
      el(root, "bt-text").textContent = noBluetoothMessage();
      // Open until read once; then one line, unfolded with a tap.
      notice.open = localStorage.getItem(BT_NOTICE_READ_KEY) !== "1";
      el<HTMLButtonElement>(root, "connect").disabled = true;
    }
    el(root, "bt-read").addEventListener("click", () => {
      localStorage.setItem(BT_NOTICE_READ_KEY, "1");
      notice.open = false;
    });
  }

  showConnection(state: ConnectionState, name: string | null, kind: DeviceKind | null): void {
    this.state = state;
    this.name = name;
    this.kind = kind;
    this.panel.dataset.connection = state;
    // Connect hides only while a device is attached; a failed set-up offers it again.
    if (state === "idle" || state === "connecting" || kind === null) delete this.panel.dataset.connected;
    else this.panel.dataset.connected = kind === "legacy" ? "legacy" : "moladis";
    const commands = kind !== "legacy" && state === "ready";
    el(this.root, "start-capture").hidden = !commands;
    el(this.root, "reconnect").hidden = state !== "reconnecting" && state !== "lost";
    if (state === "ready" || state === "transferring") this.clearError();
    if (kind === "legacy" && state === "ready") this.setLine(`${name ?? "Thesis device"} (thesis device): connected — throw, and the path appears when it stops sending`);
    else this.setLine(connectionWords(state, name, this.status));
    if (state === "idle") this.clearStatus();
    this.updateDownload();
  }

  showStatus(status: Status, transferRunning: boolean): void {
    this.status = status;
    this.transferRunning = transferRunning;
    if (this.state === "ready") this.setLine(connectionWords(this.state, this.name, status));
    el(this.root, "status").innerHTML = `
      <dt>State</dt><dd data-role="state">${status.state}</dd>
      <dt>Battery</dt><dd>${status.battery_pct === 255 ? "unknown" : `${status.battery_pct} %`}</dd>
      <dt>Firmware</dt><dd>${escapeHtml(status.firmware)}</dd>
      <dt>MTU</dt><dd data-role="mtu">${status.mtu}</dd>
      <dt>Captures held</dt><dd data-role="held">${status.captures_held}</dd>${hardwareRows(status)}
      ${status.last_peak_speed_cmps !== 0xffff ? `<dt>Newest capture</dt><dd>peak ${formatSpeed(status.last_peak_speed_cmps / 100)} (device)</dd>` : ""}
      ${status.last_result !== "ok" ? `<dt>Last command</dt><dd>${status.last_result.replace(/_/g, " ")}</dd>` : ""}`;
    this.updateDownload();
  }

  showInfo(info: DeviceInfo, battery_pct: number | null): void {
    el(this.root, "device-info").textContent = [info.manufacturer, info.model, battery_pct === null ? null : `battery ${battery_pct} %`].filter(Boolean).join(" · ");
  }

  setLine(text: string): void {
    el(this.root, "device-line").textContent = text;
  }

  /** The coach's words with the next step; the protocol's message folded under them. */
  showError(error: unknown, afterDrop = false): void {
    const message = coachMessage(error, afterDrop);
    const box = el(this.root, "error");
    box.hidden = false;
    el(this.root, "error-words").textContent = message.words;
    const detail = el<HTMLDetailsElement>(this.root, "error-detail");
    detail.hidden = message.detail === "";
    detail.open = false;
    el(this.root, "error-code").textContent = message.detail;
  }

  clearError(): void {
    el(this.root, "error").hidden = true;
  }

  showWarning(words: string): void {
    const box = el(this.root, "warning");
    box.hidden = false;
    box.textContent = words;
  }

  clearWarning(): void {
    el(this.root, "warning").hidden = true;
  }

  /** A transfer started: its phase, notes and progress (one render per animation frame). */
  followTransfer(transfer: CaptureTransfer): () => void {
    this.transferRunning = true;
    this.updateDownload();
    const notes = el(this.root, "notes");
    notes.replaceChildren();
    el(this.root, "transfer").hidden = false;
    el<HTMLDetailsElement>(this.root, "transfer").open = false; // the numbers are one line; a tap shows them
    let frame = 0;
    const offs = [
      transfer.on("progress", (p) => {
        if (!frame) frame = requestAnimationFrame(() => ((frame = 0), this.showProgress(p)));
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
    return () => {
      offs.forEach((off) => off());
      this.transferRunning = false;
      this.updateDownload();
    };
  }

  showProgress(p: TransferProgress): void {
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

  showThesisProgress(samples: number): void {
    el(this.root, "transfer").hidden = false;
    el(this.root, "phase").textContent = "receiving (thesis device)";
    el(this.root, "progress-text").textContent = `${samples} samples`;
  }

  private clearStatus(): void {
    this.status = null;
    el(this.root, "status").replaceChildren();
    el(this.root, "device-info").textContent = "";
  }

  private updateDownload(): void {
    const held = this.status?.captures_held ?? 0;
    el<HTMLButtonElement>(this.root, "download").disabled = held === 0 || this.transferRunning || this.state !== "ready";
  }
}

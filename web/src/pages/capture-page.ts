// The capture page: connect, watch the device, receive a throw, see it, save it. This file only
// wires three parts together (web/README.md, "The capture page's modules"):
//   capture/capture-controller.ts  connection + transfer, no DOM (device/connection.ts's states)
//   pages/capture/device-panel.ts  the device panel: state, status, transfer, errors
//   pages/capture/result-panel.ts  the throw, the Save form, the throws on this phone
// The thesis device's framing is its adapter's (device/thesis-adapter.ts), not the page's.
import type { AppContext } from "../app/context";
import { el } from "../app/dom";
import type { Page } from "../app/router";
import { CaptureController } from "../capture/capture-controller";
import { qualityNotes } from "../capture/quality";
import { pathFromLegacy, pathFromSession, peakSpeed_mps } from "../capture/session-path";
import { DeviceError } from "../device/device-error";
import { decodeLegacyLog, type Session } from "../frame-spec";
import type { TransferProgress } from "../capture/transfer";
import { saveDraft } from "../storage/throw-db";
import { TEMPLATE } from "./capture-template";
import { DevicePanel } from "./capture/device-panel";
import { ResultPanel } from "./capture/result-panel";
import "./capture.css";
import { loadSimulatedLogs } from "../capture/simulated-captures"; // i23 hook
import { startAllowed } from "../capture/one-throw"; // i23 hook
import type { Status } from "../frame-spec";
import { mountCameraPanel, type CameraPanel } from "../video/camera-panel"; // issue 21 hook
import { apiBindSteps, bindDevice } from "../device/bind-device"; // issue 24 row 11 hook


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
  private readonly device: DevicePanel;
  private readonly result: ResultPanel;
  private readonly controller: CaptureController;
  private readonly camera: CameraPanel; // issue 21 hook: the camera and each throw's clip
  /** i23 hook: a Start tap sent, its status not back yet (a double tap must not make two captures). */
  private startPending = false;
  private status: Status | null = null; // i23 hook: the device state Start depends on

  constructor(
    private readonly root: HTMLElement,
    private readonly ctx: AppContext,
  ) {
    this.device = new DevicePanel(root);
    // issue 21 hook: below the result card, so a throw's number, path and Save stay on a phone's first
    // screen (the field-screen test); with no throw on screen it sits right under the device panel.
    this.camera = mountCameraPanel(el(root, "throw"));
    this.result = new ResultPanel(root, ctx, (fn) => this.guard(fn), () => this.readyForNext());
    this.controller = new CaptureController({ beforeAck: (log, session, transfer) => this.storeBeforeAck(log, session, transfer.lastNotificationAt_ms, transfer.progress()) });
    const c = this.controller;
    c.on("connection", ({ state, name, kind }) => this.device.showConnection(state, name, kind));
    c.on("line", (text) => this.device.setLine(text));
    c.on("status", (status) => {
      this.device.showStatus(status, c.transfer !== null);
      this.camera.statusSeen(status.state); // issue 21 hook
      this.status = status; // i23 hook: the device answered; its state decides from here
      this.startPending = false;
      this.updateStart();
    });
    c.on("clockSet", (tie) => this.camera.clockSet(tie)); // issue 21 hook: ties the camera to the device clock
    c.on("info", ({ info, battery_pct }) => this.device.showInfo(info, battery_pct));
    c.on("warning", (words) => this.device.showWarning(words));
    c.on("error", ({ error, afterDrop }) => this.device.showError(error, afterDrop));
    c.on("transfer", (transfer) => {
      void this.result.prepareForTransfer();
      this.updateStart(); // i23 hook
      const off = this.device.followTransfer(transfer);
      const offPhase = transfer.on("phase", (phase) => {
        if (phase === "done") this.device.showProgress(transfer.progress());
        if (phase === "done" || phase === "failed") {
          off();
          offPhase();
          queueMicrotask(() => this.updateStart()); // i23 hook: after the controller let the transfer go
        }
      });
    });
    c.on("transferDone", () => void this.result.renderLocalThrows());
    c.on("thesisProgress", (n) => this.device.showThesisProgress(n));
    c.on("thesisCapture", (log) => void this.guard(() => this.showThesisThrow(log)));

    el(root, "connect").addEventListener("click", () => void this.guard(() => this.connect(() => c.connectReal())));
    el(root, "simulate").addEventListener("click", () => void this.guard(() => this.connect(() => this.connectSimulated())));
    el(root, "start-capture").addEventListener("click", () => void this.guard(() => this.startCapture())); // i23 hook
    el(root, "download").addEventListener("click", () => void this.guard(() => c.download()));
    el(root, "reconnect").addEventListener("click", () => {
      this.device.clearError();
      c.reconnectNow();
    });
    el(root, "disconnect").addEventListener("click", () => c.disconnect());
    el(root, "bind-device").addEventListener("click", () => void this.guard(() => this.bindWristband())); // issue 24 row 11
  }

  /** Issue 24 row 11: the coach binds the wristband whose throw just arrived (its id is in the header). */
  private seenDeviceId: string | null = null;
  private async bindWristband(): Promise<void> {
    const line = el(this.root, "bind-line");
    if (this.seenDeviceId === null) return;
    line.textContent = "Binding…";
    try {
      const bound = await bindDevice(this.seenDeviceId, `MOLADIS-${this.seenDeviceId.slice(-4)}`,
        apiBindSteps((keyId, secretHex) => this.controller.writeSecret(keyId, secretHex)));
      line.textContent = `Bound: its throws from now on are signed (key ${bound.keyId}).`;
    } catch (error) {
      line.textContent = `Not bound: ${(error as Error).message}`;
    }
  }

  shownAgain(): void {
    this.result.refresh();
  }

  private async connect(run: () => Promise<void>): Promise<void> {
    this.device.clearWarning();
    await run();
  }

  private async connectSimulated(): Promise<void> {
    await this.controller.connectSimulated(await loadSimulatedLogs()); // i23 hook: four different throws (capture/simulated-captures.ts)
  }

  /** Draw first (it renders on the next frame), store while it draws, ACK once stored. */
  private async storeBeforeAck(log: Uint8Array, session: Session, lastNotification_ms: number, progress: TransferProgress): Promise<void> {
    const id = crypto.randomUUID();
    const path = pathFromSession(session);
    window.moladisMetrics = { lastNotification_ms, verified_ms: performance.now(), viewReady_ms: 0, pathDrawn_ms: 0, transfer: progress };
    void this.result.showThrow({ id, kind: "moladis", path, devicePeak_mps: null, server: null }, qualityNotes(session).map((n) => n.message));
    this.result.setSaveDisabled(true); // until the draft is on disk
    await saveDraft(this.ctx.db, { id, created_ms: Date.now(), capture_log: log, device_peak_speed_mps: path ? peakSpeed_mps(path) : null });
    void this.camera.throwReceived(id, session, path); // issue 21 hook: the throw's clip, cut from the recording
    this.seenDeviceId = session.header.device_id; // issue 24 row 11 hook: a coach may bind this wristband
    el(this.root, "bind-row").hidden = this.ctx.user?.role !== "coach" || session.header.device_id === "ffffffffffff";
    this.result.setSaveDisabled(false);
  }

  private async showThesisThrow(log: Uint8Array): Promise<void> {
    const legacy = decodeLegacyLog(log); // a malformed frame (the thesis's -12.34 overflow) throws with its offset
    await this.result.showThrow({ id: crypto.randomUUID(), kind: "legacy", path: pathFromLegacy(legacy), devicePeak_mps: null, server: null }, [
      "thesis device: positions and speed as the device computed them; no raw sensor data, so this throw cannot be uploaded or reprocessed",
    ]);
  }

  // ---- i23 hooks: one throw at a time (logic in capture/one-throw.ts) ----
  private async startCapture(): Promise<void> {
    if (!startAllowed(this.status?.state ?? null, this.controller.transfer !== null, this.startPending)) return;
    this.startPending = true;
    this.updateStart();
    try {
      await this.controller.startCapture();
    } catch (error) {
      this.startPending = false;
      this.updateStart();
      throw error;
    }
  }

  private updateStart(): void {
    el<HTMLButtonElement>(this.root, "start-capture").disabled = !startAllowed(this.status?.state ?? null, this.controller.transfer !== null, this.startPending);
  }

  private readyForNext(): void {
    const name = this.controller.deviceName;
    if (this.controller.state === "ready" && name) {
      el<HTMLButtonElement>(this.root, "start-capture").focus();
      this.device.setLine(`${name}: saved — ready for the next throw`);
    } else {
      this.device.setLine("Saved. Connect a device for the next throw.");
    }
  }

  private async guard(fn: () => Promise<unknown>): Promise<void> {
    this.device.clearError();
    try {
      await fn();
    } catch (error) {
      if (error instanceof DeviceError && error.code === "cancelled") {
        if (error.step === "choose") this.device.setLine("No device chosen.");
        return; // a transfer cancelled by Disconnect needs no word
      }
      this.device.showError(error, false);
    }
  }
}

// The capture page's camera (issue 21): a switch, a camera choice, a small preview, and a clip
// kept for every throw with no tap. capture-page.ts calls the four hooks marked "issue 21"
// there; everything else lives here, so the page works the same with the camera off, refused
// or missing.
import type { Session } from "../frame-spec";
import type { PathData } from "../scene/path-data";
import { openClipDb, saveClip, type ClipDb } from "../storage/clip-db";
import { CameraError, CameraRecorder, listCameras, recordingSupported, type CameraChoice } from "./camera-recorder";
import { clipWindow } from "./clip-window";
import { captureStartPerf, type SetTimeTie } from "./clock-tie";
import { muxClip } from "./clip-muxer";
import { clipUploads } from "./clip-uploads";
import "./video.css";

const CAMERA_ON_KEY = "moladis.camera_on";
const CAMERA_CHOICE_KEY = "moladis.camera_choice";

/** What the browser tests read: each clip kept, with the numbers that placed it. */
export interface ClipRecord {
  id: string;
  offset_s: number;
  duration_s: number;
  bytes: number;
  sync_method: string;
  sync_bound_ms: number;
  frames: number;
  dropped: number;
}
declare global {
  interface Window {
    moladisClips?: ClipRecord[];
  }
}

const TEMPLATE = `
  <div class="camera-row">
    <label class="camera-switch"><input type="checkbox" data-role="camera-on" /> Record video of each throw</label>
    <select data-role="camera-choice" aria-label="Camera">
      <option value="facing:environment">Rear camera</option>
      <option value="facing:user">Front camera</option>
    </select>
  </div>
  <video data-role="camera-preview" class="camera-preview" muted playsinline hidden></video>
  <p class="muted" data-role="camera-status" aria-live="polite">Camera off: throws are captured without video.</p>`;

export class CameraPanel {
  private recorder: CameraRecorder | null = null;
  private tie: SetTimeTie | null = null;
  private capturingArrival_perf_ms: number | null = null;
  private lastState = "";
  private db: Promise<ClipDb> | null = null;
  private readonly section: HTMLElement;

  constructor(host: HTMLElement) {
    this.section = document.createElement("section");
    this.section.className = "card camera-panel";
    this.section.dataset.role = "camera-panel";
    this.section.innerHTML = TEMPLATE;
    host.after(this.section);
    const on = this.q<HTMLInputElement>("camera-on");
    const choice = this.q<HTMLSelectElement>("camera-choice");
    choice.value = localStorage.getItem(CAMERA_CHOICE_KEY) ?? "facing:environment";
    if (!recordingSupported()) {
      on.disabled = true;
      choice.disabled = true;
      this.say("This browser cannot record video here: throws are captured without video.");
      return;
    }
    on.addEventListener("change", () => void this.switchTo(on.checked));
    choice.addEventListener("change", () => {
      localStorage.setItem(CAMERA_CHOICE_KEY, choice.value);
      if (on.checked) void this.switchTo(true);
    });
    if (localStorage.getItem(CAMERA_ON_KEY) === "1") {
      on.checked = true;
      void this.switchTo(true);
    }
  }

  private q<T extends HTMLElement>(role: string): T {
    return this.section.querySelector<T>(`[data-role=${role}]`)!;
  }

  private say(text: string, state: "off" | "on" | "error" = "off"): void {
    const p = this.q("camera-status");
    p.textContent = text;
    p.dataset.state = state;
  }

  private choice(): CameraChoice {
    const value = this.q<HTMLSelectElement>("camera-choice").value;
    return value.startsWith("facing:") ? { facingMode: value.slice(7) as "environment" | "user" } : { deviceId: value.slice(7) };
  }

  private async switchTo(on: boolean): Promise<void> {
    localStorage.setItem(CAMERA_ON_KEY, on ? "1" : "0");
    this.recorder?.stop();
    this.recorder = null;
    const preview = this.q<HTMLVideoElement>("camera-preview");
    preview.hidden = true;
    preview.srcObject = null;
    if (!on) {
      this.say("Camera off: throws are captured without video.");
      return;
    }
    this.say("Starting the camera…");
    try {
      const recorder = await CameraRecorder.start(this.choice());
      this.recorder = recorder;
      preview.srcObject = recorder.stream;
      preview.hidden = false;
      void preview.play().catch(() => {});
      this.say(`Recording ${recorder.width}×${recorder.height} at ${Math.round(recorder.frame_rate_hz)} fps (${recorder.codec === "avc" ? "H.264" : "VP8"}); each throw keeps 2 s before to 1 s after its motion.`, "on");
      await this.fillCameras();
    } catch (error) {
      const on = this.q<HTMLInputElement>("camera-on");
      on.checked = false;
      localStorage.setItem(CAMERA_ON_KEY, "0");
      this.say(error instanceof CameraError ? error.message : `The camera did not start: ${(error as Error).message}`, "error");
    }
  }

  /** Camera names are known only once permission is given: add them to the choice. */
  private async fillCameras(): Promise<void> {
    const select = this.q<HTMLSelectElement>("camera-choice");
    for (const cam of await listCameras()) {
      const value = `device:${cam.deviceId}`;
      if (!cam.deviceId || select.querySelector(`option[value="${CSS.escape(value)}"]`)) continue;
      const option = document.createElement("option");
      option.value = value;
      option.textContent = cam.label || "Camera";
      select.append(option);
    }
  }

  // ---- hooks the capture page calls (issue 21) ----------------------------------------------

  /** SET_TIME was written: `before`/`after` are performance.now() around the write. */
  clockSet(tie: SetTimeTie): void {
    this.tie = tie;
  }

  /** Every status notification: the arrival of "capturing" is the fallback tie. */
  statusSeen(state: string): void {
    if (state === "capturing" && this.lastState !== "capturing") this.capturingArrival_perf_ms = performance.now();
    this.lastState = state;
  }

  /** A capture arrived whole: cut its clip from the recording and keep it with the throw. */
  async throwReceived(id: string, session: Session, path: PathData | null): Promise<void> {
    const recorder = this.recorder;
    if (!recorder) return;
    const start = captureStartPerf(Number(session.header.start_unix_ms), this.tie, this.capturingArrival_perf_ms);
    if (!start) {
      this.say("No video for this throw: the device's clock is not set and its start was not seen.", "error");
      return;
    }
    const duration_s = session.header.sample_count / (session.header.odr_mhz / 1e6);
    const span = clipWindow(path, duration_s);
    try {
      const cut = await recorder.cut(start.perf_ms + span.from_s * 1000, start.perf_ms + span.to_s * 1000);
      if (!cut) {
        this.say("No video for this throw: it happened before the recording (or longer ago than it keeps).", "error");
        return;
      }
      const muxed = await muxClip(cut);
      const offset_s = (cut.start_perf_ms - start.perf_ms) / 1000;
      this.db ??= openClipDb();
      await saveClip(await this.db, {
        id, created_ms: Date.now(), bytes: muxed.bytes, content_type: muxed.content_type, offset_s, duration_s: muxed.duration_s,
        width: cut.width, height: cut.height, frame_rate_hz: cut.frame_rate_hz, sync_method: start.method,
      });
      window.moladisClips ??= [];
      window.moladisClips.push({ id, offset_s, duration_s: muxed.duration_s, bytes: muxed.bytes.byteLength, sync_method: start.method, sync_bound_ms: start.bound_ms, frames: recorder.frames, dropped: recorder.dropped });
      this.say(`Video of the throw kept: ${muxed.duration_s.toFixed(1)} s, ${(muxed.bytes.byteLength / 1e6).toFixed(1)} MB; it uploads with the throw.`, "on");
      void clipUploads()?.flush();
    } catch (error) {
      this.say(`No video for this throw: ${(error as Error).message}`, "error");
    }
  }

  dispose(): void {
    this.recorder?.stop();
    this.recorder = null;
  }
}

export function mountCameraPanel(after: HTMLElement): CameraPanel {
  return new CameraPanel(after);
}

// The throw page's video (issue 21): the clip beside the 3D path and the speed chart, all three
// on the capture's time axis (capture time = clip time + offset_s). Playing moves the chart's
// cursor and the path's marker; a click on the chart or a drag of the path's slider seeks the
// clip; 0.25x / 0.5x / 1x, a frame back or forward, a jump to the release. With a compared
// throw that has a clip too, both play side by side, aligned at their releases.
// A throw without a clip (before this feature, camera off) shows nothing here.
import type { ThrowDetail } from "../api/client";
import { loadPlotly } from "../charts/plotly-loader";
import type { ThrowView } from "../views/throw-view";
import "./video.css";

export interface VideoMeta {
  offset_s: number;
  duration_s: number;
  frame_rate_hz: number;
  width: number;
  height: number;
  sync_method: string;
}

export async function fetchVideoMeta(throwId: string): Promise<VideoMeta | null> {
  try {
    const response = await fetch(`/api/throws/${throwId}/videos`, { credentials: "same-origin" });
    if (!response.ok) return null;
    return ((await response.json()) as VideoMeta[])[0] ?? null; // none: made without a camera, or before videos

  } catch {
    return null; // offline: the page still shows the path and the chart
  }
}

type PlotlyCursor = { relayout(root: HTMLElement, update: Record<string, unknown>): Promise<unknown> };
type PlotlyDiv = HTMLElement & { on?: (event: string, handler: (data: { points?: { x?: unknown }[] }) => void) => void };

const RATES = [0.25, 0.5, 1] as const;

export class VideoPanel {
  readonly video: HTMLVideoElement;
  private other: HTMLVideoElement | null = null;
  private frame = 0;
  private readonly offs: (() => void)[] = [];
  private lastCursor_s = Number.NaN;

  constructor(
    private readonly section: HTMLElement,
    private readonly detail: ThrowDetail,
    private readonly meta: VideoMeta,
    private readonly view: ThrowView,
    private readonly compared: { detail: ThrowDetail; meta: VideoMeta } | null,
  ) {
    section.innerHTML = `
      <div class="${compared ? "video-pair" : ""}">
        <figure><video data-role="clip" preload="auto" playsinline muted src="/api/throws/${detail.id}/video"></video>
        ${compared ? `<figcaption>This throw</figcaption></figure><figure><video data-role="clip-compared" preload="auto" playsinline muted src="/api/throws/${compared.detail.id}/video"></video><figcaption>Compared throw, aligned at release</figcaption>` : ""}</figure>
      </div>
      <div class="video-controls" role="group" aria-label="Video">
        <button type="button" data-role="video-play" aria-label="Play the video">▶</button>
        ${RATES.map((r) => `<button type="button" data-rate="${r}" aria-pressed="${r === 1}">${r}×</button>`).join("")}
        <button type="button" data-role="frame-back" aria-label="One frame back">◀︎ frame</button>
        <button type="button" data-role="frame-forward" aria-label="One frame forward">frame ▶︎</button>
        <button type="button" data-role="jump-release">Jump to release</button>
        <span class="mono" data-role="video-time">–</span>
      </div>`;
    this.video = section.querySelector<HTMLVideoElement>("[data-role=clip]")!;
    this.other = section.querySelector<HTMLVideoElement>("[data-role=clip-compared]");
    this.wire();
  }

  private q<T extends HTMLElement>(role: string): T {
    return this.section.querySelector<T>(`[data-role=${role}]`)!;
  }

  /** Capture time of the main clip's current position. */
  get time_s(): number {
    return this.video.currentTime + this.meta.offset_s;
  }

  /** Seeks the clip (and the compared one, aligned at release) to capture time `t_s`. */
  seekTo(t_s: number): void {
    const wanted_s = t_s - this.meta.offset_s;
    const end_s = Math.max(0, this.video.duration || this.meta.duration_s);
    // the path covers the whole capture, the clip only the motion and its margins: a moment
    // outside the clip shows its first or last frame, and the panel says so
    this.section.dataset.clamped = wanted_s < 0 ? "start" : wanted_s > end_s ? "end" : "";
    this.video.currentTime = Math.min(Math.max(0, wanted_s), end_s);
    this.follow();
  }

  private follow(): void {
    const t = this.time_s;
    this.view.setTime(t);
    void this.cursor(t);
    const outside = { start: " · before the clip starts", end: " · after the clip ends" }[this.section.dataset.clamped ?? ""] ?? "";
    this.q("video-time").textContent = `${t.toFixed(3)} s (release ${this.detail.peak_time_s.toFixed(3)} s)${outside}`;
    if (this.other && this.compared) {
      // the same moment relative to each throw's release
      const target = t - this.detail.peak_time_s + this.compared.detail.peak_time_s - this.compared.meta.offset_s;
      if (Math.abs(this.other.currentTime - target) > 0.05 || this.video.paused) this.other.currentTime = Math.max(0, target);
    }
  }

  private async cursor(t_s: number): Promise<void> {
    if (Math.abs(t_s - this.lastCursor_s) < 1e-4) return;
    this.lastCursor_s = t_s;
    const chart = this.view.chartElement;
    if (!chart.querySelector(".main-svg")) return; // not drawn yet
    const Plotly = (await loadPlotly()) as unknown as PlotlyCursor;
    await Plotly.relayout(chart, { shapes: [{ type: "line", x0: t_s, x1: t_s, yref: "paper", y0: 0, y1: 1, line: { color: "#ff4d6d", width: 2 } }] });
    chart.dataset.cursor = String(t_s);
  }

  private wire(): void {
    const play = this.q<HTMLButtonElement>("video-play");
    play.addEventListener("click", () => {
      if (this.video.paused) void this.video.play().then(() => this.other?.play());
      else {
        this.video.pause();
        this.other?.pause();
      }
    });
    this.video.addEventListener("play", () => {
      play.textContent = "❚❚";
      this.section.dataset.clamped = ""; // playing runs inside the clip
      const tick = () => {
        this.follow();
        if (!this.video.paused) this.frame = requestAnimationFrame(tick);
      };
      this.frame = requestAnimationFrame(tick);
    });
    this.video.addEventListener("pause", () => {
      play.textContent = "▶";
      cancelAnimationFrame(this.frame);
      this.follow();
    });
    this.video.addEventListener("seeked", () => this.follow());
    this.video.addEventListener("loadedmetadata", () => this.follow());
    this.section.querySelectorAll<HTMLButtonElement>("[data-rate]").forEach((button) => {
      button.addEventListener("click", () => {
        const rate = Number(button.dataset.rate);
        this.video.playbackRate = rate;
        if (this.other) this.other.playbackRate = rate;
        this.section.querySelectorAll("[data-rate]").forEach((b) => b.setAttribute("aria-pressed", String(b === button)));
      });
    });
    const step = (direction: 1 | -1) => {
      this.video.pause();
      this.other?.pause();
      this.seekTo(this.time_s + direction / (this.meta.frame_rate_hz || 30));
    };
    this.q("frame-back").addEventListener("click", () => step(-1));
    this.q("frame-forward").addEventListener("click", () => step(1));
    this.q("jump-release").addEventListener("click", () => {
      this.video.pause();
      this.other?.pause();
      this.seekTo(this.detail.peak_time_s);
    });
    this.offs.push(this.view.onSeek((t) => {
      this.video.pause();
      this.seekTo(t);
    }));
    void this.view.chartDrawn().then(() => {
      const chart = this.view.chartElement as PlotlyDiv;
      chart.on?.("plotly_click", (data) => {
        const x = Number(data.points?.[0]?.x);
        if (Number.isFinite(x)) {
          this.video.pause();
          this.seekTo(x);
        }
      });
    });
  }

  dispose(): void {
    cancelAnimationFrame(this.frame);
    this.offs.forEach((off) => off());
    this.video.pause();
    this.video.removeAttribute("src");
    this.video.load();
  }
}

/** Adds the video beside the view when the throw has a clip; null (nothing shown) otherwise. */
export async function mountVideoPanel(viewCard: HTMLElement, detail: ThrowDetail, view: ThrowView, compared: ThrowDetail | null): Promise<VideoPanel | null> {
  const [meta, otherMeta] = await Promise.all([fetchVideoMeta(detail.id), compared ? fetchVideoMeta(compared.id) : Promise.resolve(null)]);
  if (!meta) return null;
  const section = document.createElement("div");
  section.className = "video-panel";
  section.dataset.role = "video-panel";
  const body = document.createElement("div");
  body.className = "throw-with-video";
  // the clip first, the 3D path and its slider beside it (one column on a phone)
  const viewParts = [...viewCard.childNodes];
  const right = document.createElement("div");
  right.append(...viewParts);
  body.append(section, right);
  viewCard.replaceChildren(body);
  view.pathView?.resize(); // its canvas moved into a narrower column
  return new VideoPanel(section, detail, meta, view, compared && otherMeta ? { detail: compared, meta: otherMeta } : null);
}

// One throw on screen: the 3D path (views, replay slider, legend) and the speed chart.
// Used by the capture page and the throw detail page alike.
import { el, fmt } from "../app/dom";
import { indexOfMax, TYPICAL_STANDING_WRIST_HEIGHT_M, type PathData } from "../scene/path-data";
import { PathView, webglAvailable, type ViewName } from "../scene/path-view";
import { speedGradientCss } from "../scene/speed-colors";
import "./throw-view.css";
import { speedFactor, unitLabel } from "../app/speed-format";

export class ThrowView {
  readonly pathView: PathView | null;
  private path: PathData | null = null;
  private overlay: PathData | null = null;
  private playing = 0;
  private chartPending: Promise<void> = Promise.resolve();
  private readonly slider: HTMLInputElement;
  private readonly timeLabel: HTMLElement;
  private readonly chart: HTMLElement;
  /** Told the capture time the coach dragged the replay slider to (issue 21: the video follows). */
  private readonly seekListeners = new Set<(t_s: number) => void>();

  /** `chartHost`: where the speed chart goes when not right under the 3D view (the capture
   * page keeps its Save form above the chart, inside the first screen of a phone). */
  constructor(private readonly root: HTMLElement, options: { chartHost?: HTMLElement } = {}) {
    root.innerHTML = `
      <div class="scene-wrap">
        <div class="scene" data-role="scene"></div>
        <div class="scene-tools" role="group" aria-label="Camera">
          <button type="button" data-view="orbit" aria-pressed="true">3D</button>
          <button type="button" data-view="top" aria-pressed="false">Top</button>
          <button type="button" data-view="side" aria-pressed="false">Side</button>
        </div>
        <div class="legend" aria-label="Speed colours">
          <span data-role="legend-min">0</span><span class="legend-bar" style="background:${speedGradientCss()}"></span><span data-role="legend-max">–</span> <span data-role="legend-unit">m/s</span>
          <span class="legend-release">● release</span>
          <span class="legend-release legend-overlay-release" data-role="legend-overlay" hidden>● compared release</span>
        </div>
      </div>
      <div class="scene-scale" aria-label="Scale and directions">grid 1 m · <span class="legend-arrow">→</span> throw · axes <b class="ax-x">x</b> <b class="ax-y">y</b> <b class="ax-z">z↑</b> · ground <span data-role="ground-rule">–</span></div>
      <div class="replay">
        <button type="button" data-role="play" aria-label="Replay the throw">▶</button>
        <input type="range" data-role="slider" min="0" max="1000" value="1000" step="1" aria-label="Replay time" />
        <span data-role="time" class="mono">–</span>
      </div>
      ${options.chartHost ? "" : `<div class="chart" data-role="chart" aria-label="Hand speed over time"></div>`}`;
    if (options.chartHost) options.chartHost.innerHTML = `<div class="chart" data-role="chart" aria-label="Hand speed over time"></div>`;
    this.slider = el<HTMLInputElement>(root, "slider");
    this.timeLabel = el(root, "time");
    this.chart = el(options.chartHost ?? root, "chart");
    const scene = el(root, "scene");
    if (webglAvailable()) {
      this.pathView = new PathView(scene);
    } else {
      this.pathView = null;
      scene.innerHTML = `<p class="notice">This browser cannot draw 3D (WebGL is off). The speed chart below still shows the throw.</p>`;
    }
    root.querySelectorAll<HTMLButtonElement>("[data-view]").forEach((button) => {
      button.addEventListener("click", () => {
        this.pathView?.setView(button.dataset.view as ViewName);
        root.querySelectorAll("[data-view]").forEach((b) => b.setAttribute("aria-pressed", String(b === button)));
      });
    });
    this.slider.addEventListener("input", () => {
      this.stop();
      this.seek(Number(this.slider.value) / 1000);
      const t0 = this.path?.time_s[0] ?? 0;
      for (const l of this.seekListeners) l(t0 + (Number(this.slider.value) / 1000) * this.duration_s());
    });
    el(root, "play").addEventListener("click", () => (this.playing ? this.stop() : this.play()));
  }

  /** Draws the throw; the chart follows once plotly has loaded. */
  show(path: PathData, overlay: PathData | null = null): void {
    this.stop();
    this.pathView?.resize(); // the view may have been hidden until now
    this.path = path;
    this.overlay = overlay;
    this.pathView?.setPath(path);
    this.pathView?.setOverlay(overlay);
    const peak = Math.max(path.speed_mps[indexOfMax(path.speed_mps)] ?? 0, overlay ? (overlay.speed_mps[indexOfMax(overlay.speed_mps)] ?? 0) : 0);
    el(this.root, "legend-max").textContent = fmt(peak * speedFactor(), 1);
    el(this.root, "legend-unit").textContent = unitLabel();
    el(this.root, "legend-overlay").hidden = overlay === null;
    el(this.root, "ground-rule").textContent =
      path.wrist_height_m === null
        ? `${fmt(TYPICAL_STANDING_WRIST_HEIGHT_M, 2, "m")} below the start (typical wrist height)`
        : `${fmt(path.wrist_height_m, 2, "m")} below the start (athlete's wrist height)`;
    this.slider.value = "1000";
    this.timeLabel.textContent = `${fmt(this.duration_s(), 2)} s`;
    // The chart waits for the path's first frame: loading and parsing plotly on the main thread
    // would otherwise hold back the 3D path the coach is waiting for.
    this.chartPending = this.afterNextPathRender().then(() => this.drawChart());
  }

  private afterNextPathRender(): Promise<void> {
    const view = this.pathView;
    if (!view) return Promise.resolve();
    return new Promise((resolve) => {
      const off = view.onRender(() => {
        off();
        resolve();
      });
      view.requestRender();
    });
  }

  /** Draws the chart again (the speed unit changed). */
  redrawChart(): void {
    if (!this.path) return;
    const peak = Math.max(this.path.speed_mps[indexOfMax(this.path.speed_mps)] ?? 0, this.overlay ? (this.overlay.speed_mps[indexOfMax(this.overlay.speed_mps)] ?? 0) : 0);
    el(this.root, "legend-max").textContent = fmt(peak * speedFactor(), 1);
    el(this.root, "legend-unit").textContent = unitLabel();
    this.chartPending = this.drawChart();
  }

  /** Prepares WebGL while a transfer runs, so the throw draws quickly when it is in. */
  warmUp(): void {
    this.pathView?.warmUp();
  }

  /** Resolves when the chart is on screen (plotly loaded and drawn). */
  chartDrawn(): Promise<void> {
    return this.chartPending;
  }

  private async drawChart(): Promise<void> {
    if (!this.path) return;
    const { drawSpeedChart } = await import("../charts/speed-chart");
    await drawSpeedChart(this.chart, this.overlay ? [this.path, this.overlay] : [this.path]);
  }

  private duration_s(): number {
    const t = this.path?.time_s;
    return t && t.length ? (t[t.length - 1] ?? 0) - (t[0] ?? 0) : 0;
  }

  private seek(fraction: number): void {
    if (!this.path) return;
    const t0 = this.path.time_s[0] ?? 0;
    const t = t0 + fraction * this.duration_s();
    this.pathView?.setReplayTime(fraction >= 1 ? null : t);
    this.timeLabel.textContent = `${fmt(t - t0, 2)} s`;
  }

  private play(): void {
    if (!this.path) return;
    const duration_ms = Math.max(1, this.duration_s() * 1000);
    const startFraction = Number(this.slider.value) >= 1000 ? 0 : Number(this.slider.value) / 1000;
    const start = performance.now() - startFraction * duration_ms;
    el(this.root, "play").textContent = "❚❚";
    const step = () => {
      const fraction = Math.min(1, (performance.now() - start) / duration_ms);
      this.slider.value = String(Math.round(fraction * 1000));
      this.seek(fraction);
      if (fraction < 1) this.playing = requestAnimationFrame(step);
      else this.stop();
    };
    this.playing = requestAnimationFrame(step);
  }

  private stop(): void {
    if (this.playing) cancelAnimationFrame(this.playing);
    this.playing = 0;
    el(this.root, "play").textContent = "▶";
  }

  /** The chart's element (issue 21: the video panel draws its cursor there and seeks on a click). */
  get chartElement(): HTMLElement {
    return this.chart;
  }

  /** Moves the slider and the hand marker to capture time `t_s` (issue 21: the video drives it). */
  setTime(t_s: number): void {
    if (!this.path) return;
    this.stop();
    const t0 = this.path.time_s[0] ?? 0;
    const fraction = Math.min(1, Math.max(0, (t_s - t0) / Math.max(1e-9, this.duration_s())));
    this.slider.value = String(Math.min(999, Math.round(fraction * 1000)));
    this.pathView?.setReplayTime(t_s);
    this.timeLabel.textContent = `${fmt(t_s - t0, 2)} s`;
  }

  onSeek(listener: (t_s: number) => void): () => void {
    this.seekListeners.add(listener);
    return () => this.seekListeners.delete(listener);
  }

  dispose(): void {
    this.stop();
    this.pathView?.dispose();
    void import("../charts/plotly-loader").then((m) => m.purgeChart(this.chart));
  }
}

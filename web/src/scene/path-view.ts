// The throw in 3D: the hand's path coloured by speed, the release point(s), the 2.5 m circle,
// a 1 m ground grid with x/y/z axes and the throwing direction; orbit and zoom; top and side
// views; replay up to a time. The ground lies the athlete's standing wrist height below the
// start position (groundZ_m), on the capture page and the throw page alike.
//
// Touch: a vertical one-finger swipe scrolls the page (touch-action: pan-y), a horizontal one
// orbits about the vertical axis, two fingers zoom and tilt. Chosen over "tap to unlock" because
// a coach with one hand free never meets a locked page or a mode to remember; Top/Side give the
// other views in one tap.
// Renders on demand (as the three.js editor does): anything that changes the picture marks it
// dirty, and at most one render happens per animation frame. A still scene costs nothing.
import {
  ArrowHelper,
  AxesHelper,
  BufferGeometry,
  Color,
  GridHelper,
  Group,
  Line,
  LineBasicMaterial,
  LineLoop,
  Mesh,
  MeshBasicMaterial,
  PerspectiveCamera,
  Scene,
  SphereGeometry,
  TOUCH,
  Vector3,
  WebGLRenderer,
  Float32BufferAttribute,
  type Material,
  type Object3D,
} from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";
import { Line2 } from "three/examples/jsm/lines/Line2.js";
import { LineGeometry } from "three/examples/jsm/lines/LineGeometry.js";
import { LineMaterial } from "three/examples/jsm/lines/LineMaterial.js";
import { headingAt } from "./align";
import { groundZ_m, indexAtTime, pathFromArrays, type PathData } from "./path-data";
import { speedColor } from "./speed-colors";

export type ViewName = "orbit" | "top" | "side";

const CIRCLE_RADIUS_M = 1.25; // the discus circle is 2.5 m across
export const GRID_SIZE_M = 10;
export const GRID_CELL_M = 1;
const AXES_LENGTH_M = 1;
const DIRECTION_ARROW_M = 2.5;
const OVERLAY_COLOR = 0xf08a24;

interface DrawnPath {
  data: PathData;
  line: Line2;
  geometry: LineGeometry;
  material: LineMaterial;
  segments: number;
}

export class PathView {
  readonly canvas: HTMLCanvasElement;
  /** Frames actually rendered, for the orbit frame-rate measurement. */
  renderCount = 0;
  /** Main-thread time spent in renderer.render, summed. */
  renderTime_ms = 0;
  /** performance.now() of the last render that showed a path. */
  lastPathRender_ms = 0;
  private readonly renderer: WebGLRenderer;
  private readonly scene = new Scene();
  private readonly camera = new PerspectiveCamera(45, 1, 0.05, 200);
  private readonly controls: OrbitControls;
  private readonly world = new Group();
  private readonly ground = new Group();
  private readonly disposables: { dispose(): void }[] = [];
  private main: DrawnPath | null = null;
  private overlay: DrawnPath | null = null;
  private readonly releaseMarker: Mesh;
  private readonly overlayReleaseMarker: Mesh;
  private readonly handMarker: Mesh;
  private releaseDrop: Line | null = null;
  private dirty = false;
  private frame = 0;
  private readonly resizeObserver: ResizeObserver;
  private readonly renderListeners = new Set<() => void>();
  private center = new Vector3();
  private radius_m = 3;

  constructor(private readonly container: HTMLElement) {
    // preserveDrawingBuffer: the browser tests read the pixels back to prove a path is drawn.
    this.renderer = new WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(2, window.devicePixelRatio || 1));
    this.canvas = this.renderer.domElement;
    this.canvas.className = "path-canvas";
    this.canvas.setAttribute("aria-label", "3D view of the hand's path, coloured by speed");
    container.append(this.canvas);

    this.scene.background = new Color(0x0f1720);
    this.camera.up.set(0, 0, 1); // the spec's earth frame has z up
    this.controls = new OrbitControls(this.camera, this.canvas);
    this.controls.enableDamping = false; // damping needs a render every frame
    this.controls.touches = { ONE: TOUCH.ROTATE, TWO: TOUCH.DOLLY_ROTATE };
    this.controls.addEventListener("change", () => this.requestRender());
    // After OrbitControls (which sets "none"): the browser keeps vertical swipes for scrolling
    // and cancels the pointer, so the page never gets stuck under the canvas.
    this.canvas.style.touchAction = "pan-y";

    this.scene.add(this.world);
    this.world.add(this.ground);

    const markerGeometry = new SphereGeometry(0.06, 20, 14);
    this.disposables.push(markerGeometry);
    this.releaseMarker = new Mesh(markerGeometry, this.track(new MeshBasicMaterial({ color: 0xffffff })));
    this.overlayReleaseMarker = new Mesh(markerGeometry, this.track(new MeshBasicMaterial({ color: OVERLAY_COLOR })));
    this.handMarker = new Mesh(markerGeometry, this.track(new MeshBasicMaterial({ color: 0xff4d6d })));
    this.releaseMarker.visible = false;
    this.overlayReleaseMarker.visible = false;
    this.handMarker.visible = false;
    this.world.add(this.releaseMarker, this.overlayReleaseMarker, this.handMarker);

    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(container);
    this.resize();
  }

  onRender(listener: () => void): () => void {
    this.renderListeners.add(listener);
    return () => this.renderListeners.delete(listener);
  }

  setPath(data: PathData): void {
    this.clearPath("main");
    this.main = this.drawPath(data, null);
    this.placeMarkers();
    this.buildGround();
    this.setView("orbit");
  }

  /** Compiles the WebGL programs before the real throw arrives (compiling is most of a first
   * render): a stand-in path and ground are built, compiled without drawing, and removed; the
   * real ones reuse the cached programs. */
  warmUp(): void {
    if (this.main) return;
    const standIn = pathFromArrays({ time_s: [0, 0.5, 1], x_m: [0, 0.1, 0.2], y_m: [0, 0, 0.1], z_m: [0, 0.1, 0], speed_mps: [0, 1, 0.5] });
    this.main = this.drawPath(standIn, null);
    this.buildGround();
    this.overlay = this.drawPath(standIn, OVERLAY_COLOR);
    this.renderer.compile(this.scene, this.camera);
    this.clearPath("main");
    this.clearPath("overlay");
    this.clearGround();
  }

  /** A second throw drawn in one colour, for comparison; null removes it. */
  setOverlay(data: PathData | null): void {
    this.clearPath("overlay");
    this.overlayReleaseMarker.visible = false;
    if (data) {
      this.overlay = this.drawPath(data, OVERLAY_COLOR);
      const r = data.release_index;
      this.overlayReleaseMarker.position.set(data.x_m[r] ?? 0, data.y_m[r] ?? 0, data.z_m[r] ?? 0);
      this.overlayReleaseMarker.visible = true;
      this.canvas.dataset.overlayRelease = [data.x_m[r], data.y_m[r], data.z_m[r]].map((v) => (v ?? 0).toFixed(4)).join(",");
    } else {
      delete this.canvas.dataset.overlayRelease;
    }
    this.requestRender();
  }

  /** Release points on screen (CSS pixels in the canvas), for the browser tests and labels. */
  releasePointsOnScreen(): { main: [number, number] | null; overlay: [number, number] | null } {
    const project = (m: Mesh): [number, number] | null => {
      if (!m.visible) return null;
      const v = m.position.clone().project(this.camera);
      return [((v.x + 1) / 2) * this.canvas.clientWidth, ((1 - v.y) / 2) * this.canvas.clientHeight];
    };
    return { main: project(this.releaseMarker), overlay: project(this.overlayReleaseMarker) };
  }

  /** Draws the path up to `t_s` with the hand marker there; null shows the whole throw. */
  setReplayTime(t_s: number | null): void {
    for (const drawn of [this.main, this.overlay]) {
      if (!drawn) continue;
      const i = t_s === null ? drawn.segments : Math.min(drawn.segments, indexAtTime(drawn.data, t_s));
      drawn.geometry.instanceCount = Math.max(0, i);
    }
    if (this.main) {
      const path = this.main.data;
      const i = t_s === null ? path.time_s.length - 1 : indexAtTime(path, t_s);
      this.handMarker.position.set(path.x_m[i] ?? 0, path.y_m[i] ?? 0, path.z_m[i] ?? 0);
      this.handMarker.visible = t_s !== null;
    }
    this.requestRender();
  }

  setView(view: ViewName): void {
    const c = this.center;
    const d = this.radius_m * 2.6;
    if (view === "top") this.camera.position.set(c.x, c.y - d * 0.001, c.z + d);
    else if (view === "side") this.camera.position.set(c.x, c.y - d, c.z);
    else this.camera.position.set(c.x + d * 0.7, c.y - d * 0.7, c.z + d * 0.55);
    this.controls.target.copy(c);
    this.controls.update();
    this.requestRender();
  }

  requestRender(): void {
    this.dirty = true;
    if (this.frame) return;
    this.frame = requestAnimationFrame(() => {
      this.frame = 0;
      if (!this.dirty) return;
      this.dirty = false;
      const t0 = performance.now();
      this.renderer.render(this.scene, this.camera);
      this.renderTime_ms += performance.now() - t0;
      this.renderCount++;
      // read by the orbit frame-rate measurement (browser tests)
      this.canvas.dataset.renders = String(this.renderCount);
      this.canvas.dataset.renderMs = this.renderTime_ms.toFixed(1);
      if (this.main) this.lastPathRender_ms = performance.now();
      for (const listener of this.renderListeners) listener();
    });
  }

  dispose(): void {
    if (this.frame) cancelAnimationFrame(this.frame);
    this.resizeObserver.disconnect();
    this.controls.dispose();
    this.clearPath("main");
    this.clearPath("overlay");
    this.clearGround();
    for (const d of this.disposables) d.dispose();
    this.renderer.dispose();
    this.renderer.forceContextLoss();
    this.canvas.remove();
  }

  private track<T extends Material>(material: T): T {
    this.disposables.push(material);
    return material;
  }

  private drawPath(data: PathData, solidColor: number | null): DrawnPath {
    const n = data.time_s.length;
    const positions = new Float32Array(n * 3);
    const colors = new Float32Array(n * 3);
    let maxSpeed = 0;
    for (let i = 0; i < n; i++) maxSpeed = Math.max(maxSpeed, data.speed_mps[i] ?? 0);
    const solid = solidColor === null ? null : new Color(solidColor);
    for (let i = 0; i < n; i++) {
      positions[i * 3] = data.x_m[i] ?? 0;
      positions[i * 3 + 1] = data.y_m[i] ?? 0;
      positions[i * 3 + 2] = data.z_m[i] ?? 0;
      const [r, g, b] = solid ? [solid.r, solid.g, solid.b] : speedColor(maxSpeed > 0 ? (data.speed_mps[i] ?? 0) / maxSpeed : 0);
      colors[i * 3] = r;
      colors[i * 3 + 1] = g;
      colors[i * 3 + 2] = b;
    }
    if (n === 1) {
      // a single sample still needs a segment to show up
      return this.drawPath({ ...data, time_s: Float64Array.of(0, 0), x_m: Float64Array.of(data.x_m[0] ?? 0, data.x_m[0] ?? 0), y_m: Float64Array.of(data.y_m[0] ?? 0, data.y_m[0] ?? 0), z_m: Float64Array.of(data.z_m[0] ?? 0, data.z_m[0] ?? 0), speed_mps: Float64Array.of(0, 0) }, solidColor);
    }
    const geometry = new LineGeometry();
    geometry.setPositions(positions);
    geometry.setColors(colors);
    const material = new LineMaterial({ linewidth: solid ? 2.5 : 4, vertexColors: true, worldUnits: false });
    material.resolution.set(this.canvas.clientWidth || 1, this.canvas.clientHeight || 1);
    const line = new Line2(geometry, material);
    line.computeLineDistances();
    this.world.add(line);
    return { data, line, geometry, material, segments: n - 1 };
  }

  private clearPath(which: "main" | "overlay"): void {
    const drawn = which === "main" ? this.main : this.overlay;
    if (!drawn) return;
    this.world.remove(drawn.line);
    drawn.geometry.dispose();
    drawn.material.dispose();
    if (which === "main") this.main = null;
    else this.overlay = null;
  }

  private placeMarkers(): void {
    const path = this.main?.data;
    if (!path) return;
    const r = path.release_index;
    this.releaseMarker.position.set(path.x_m[r] ?? 0, path.y_m[r] ?? 0, path.z_m[r] ?? 0);
    this.releaseMarker.visible = true;
    this.handMarker.visible = false;
    // read by the browser tests (compare aligned at release): world coordinates, metres
    this.canvas.dataset.release = [path.x_m[r], path.y_m[r], path.z_m[r]].map((v) => (v ?? 0).toFixed(4)).join(",");

    let minX = Infinity, maxX = -Infinity, minY = Infinity, maxY = -Infinity, minZ = Infinity, maxZ = -Infinity;
    for (let i = 0; i < path.time_s.length; i++) {
      const x = path.x_m[i] ?? 0, y = path.y_m[i] ?? 0, z = path.z_m[i] ?? 0;
      minX = Math.min(minX, x); maxX = Math.max(maxX, x);
      minY = Math.min(minY, y); maxY = Math.max(maxY, y);
      minZ = Math.min(minZ, z); maxZ = Math.max(maxZ, z);
    }
    this.center.set((minX + maxX) / 2, (minY + maxY) / 2, (minZ + maxZ) / 2);
    this.radius_m = Math.max(1.5, Math.hypot(maxX - minX, maxY - minY, maxZ - minZ) / 2);
  }

  private clearGround(): void {
    for (const child of [...this.ground.children]) {
      this.ground.remove(child);
      disposeObject(child);
    }
    if (this.releaseDrop) {
      this.world.remove(this.releaseDrop);
      disposeObject(this.releaseDrop);
      this.releaseDrop = null;
    }
  }

  /** Grid and circle on the ground, centred under the middle of the path (the thrower turns
   * about the circle's centre, so the hand's path is roughly centred on it). */
  private buildGround(): void {
    this.clearGround();
    const path = this.main?.data;
    if (!path) return;
    const groundZ = groundZ_m(path);
    const grid = new GridHelper(GRID_SIZE_M, GRID_SIZE_M / GRID_CELL_M, 0x5b6b7b, 0x2c3a48);
    grid.rotation.x = Math.PI / 2; // GridHelper lies in x-z; our ground is x-y
    grid.position.set(this.center.x, this.center.y, groundZ);
    this.ground.add(grid);

    const ring: number[] = [];
    for (let i = 0; i < 128; i++) {
      const a = (i / 128) * Math.PI * 2;
      ring.push(this.center.x + CIRCLE_RADIUS_M * Math.cos(a), this.center.y + CIRCLE_RADIUS_M * Math.sin(a), groundZ + 0.002);
    }
    const ringGeometry = new BufferGeometry();
    ringGeometry.setAttribute("position", new Float32BufferAttribute(ring, 3));
    this.ground.add(new LineLoop(ringGeometry, new LineBasicMaterial({ color: 0xffffff })));

    // x red, y green, z (up) blue, 1 m long, at the circle's centre
    // Muted colours, like the grid: the speed-coloured path stays the only vivid thing in the
    // scene (the browser tests count its vivid pixels to know it is drawn).
    const axes = new AxesHelper(AXES_LENGTH_M);
    axes.setColors(new Color(0xc89696), new Color(0x96c896), new Color(0x9696c8));
    axes.position.set(this.center.x, this.center.y, groundZ + 0.004);
    this.ground.add(axes);
    // the throwing direction: where the hand was heading, horizontally, at release
    const heading = headingAt(path, path.release_index);
    const arrow = new ArrowHelper(new Vector3(Math.cos(heading), Math.sin(heading), 0), new Vector3(this.center.x, this.center.y, groundZ + 0.006), DIRECTION_ARROW_M, 0xcdc396, 0.35, 0.2);
    this.ground.add(arrow);

    const r = path.release_index;
    const rx = path.x_m[r] ?? 0, ry = path.y_m[r] ?? 0, rz = path.z_m[r] ?? 0;
    const dropGeometry = new BufferGeometry();
    dropGeometry.setAttribute("position", new Float32BufferAttribute([rx, ry, rz, rx, ry, groundZ], 3));
    this.releaseDrop = new Line(dropGeometry, new LineBasicMaterial({ color: 0xdddddd, transparent: true, opacity: 0.6 }));
    this.world.add(this.releaseDrop);
  }

  /** Matches the canvas to its container now (also called by the ResizeObserver), so a view
   * that was hidden does not draw its first frame at the wrong size. */
  resize(): void {
    const width = Math.max(1, this.container.clientWidth);
    const height = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(width, height, true);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
    for (const drawn of [this.main, this.overlay]) drawn?.material.resolution.set(width, height);
    this.requestRender();
  }
}

function disposeObject(object: Object3D): void {
  // Helpers (grid, axes, arrow) know their own parts; an arrow has no geometry of its own.
  const helper = object as Object3D & { dispose?: () => void };
  if (typeof helper.dispose === "function") {
    helper.dispose();
    return;
  }
  const withGeometry = object as Object3D & { geometry?: { dispose(): void }; material?: Material | Material[] };
  withGeometry.geometry?.dispose();
  const material = withGeometry.material;
  if (Array.isArray(material)) material.forEach((m) => m.dispose());
  else material?.dispose();
}

/** True when this browser can draw WebGL at all (some locked-down phones cannot). */
export function webglAvailable(): boolean {
  try {
    const canvas = document.createElement("canvas");
    return Boolean(canvas.getContext("webgl2") ?? canvas.getContext("webgl"));
  } catch {
    return false;
  }
}

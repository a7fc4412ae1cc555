// The coach's live view (issue 20, point 6): several wristbands at once, each bound to an
// athlete once; every throw a bound wristband holds comes over on its own, is listed under its
// athlete with its release speed, uploads without a tap, and can be moved or deleted with undo.
// The state is live/live-session.ts's; this file only renders it and passes the coach's taps.
// An athlete logged in gets the same page with every wristband bound to themselves.
import { api, call, type AthletePublic, type ThrowDetail } from "../../api/client";
import type { AppContext } from "../../app/context";
import { el, escapeHtml } from "../../app/dom";
import type { Page } from "../../app/router";
import { loadAthletes } from "../../app/session";
import { formatSpeed, rangeWords, SPEED_HEADLINE } from "../../app/speed-format";
import { pathFromSession, peakSpeed_mps } from "../../capture/session-path";
import { bluetoothAvailable, noBluetoothMessage, requestDevice } from "../../device/choose-device";
import { DeviceError } from "../../device/device-error";
import type { DeviceLike } from "../../device/gatt-like";
import { getThrow, type UploadStatus } from "../../storage/throw-db";
import { watchUntilHeard } from "../../live/advertisements";
import { storedBindings, type Binding } from "../../live/bindings";
import { LiveSession, type LiveThrow, type WristbandView } from "../../live/live-session";
import { liveStore } from "../../live/live-store";
import { captureThrowId } from "../../live/throw-identity";
import { BluetoothWristband } from "../../live/wristband";
import { heldWords, lastSeenWords, modeSwitchWords, modeWords, STORAGE_ERROR_WORDS, STORING_WORDS, takenWords, throwTime, uploadWords, vaultFullWords, WAITING_WORDS } from "./live-words";
import "./live.css";

const TEMPLATE = `
  <section class="card" data-role="live">
    <h1>Live session</h1>
    <p class="muted" data-role="live-intro">Connect each wristband once and choose whose it is. From then on every throw it holds comes to this page by itself, oldest first, and uploads without a tap; a wristband that was out of range sends what it kept when it is back.</p>
    <p class="error" data-role="live-login" hidden>Log in to bind wristbands to athletes: <a href="/login" data-link>Log in</a>.</p>
    <p class="error" data-role="live-no-bluetooth" hidden></p>
    <div class="row">
      <button type="button" data-role="add-wristband">Add wristband</button>
      <label>Implement <input name="implement" type="number" step="0.25" min="0.5" max="10" value="2" data-role="implement"> kg</label>
    </div>
    <p data-role="live-line" aria-live="polite"></p>
    <ul class="live-wristbands" data-role="wristbands"></ul>
  </section>
  <section class="card" data-role="live-throws-card">
    <h2>Throws</h2>
    <p class="muted" data-role="live-empty">No throws yet: they appear here as the wristbands send them.</p>
    <div data-role="athlete-groups"></div>
  </section>`;

/** One live page for the life of the tab: looking at a history between throws keeps every
 * wristband connected and pulling. */
let kept: { root: HTMLElement; view: LiveView } | null = null;

export function page(ctx: AppContext): Page {
  return {
    mount(container) {
      if (!kept) {
        const root = document.createElement("div");
        root.innerHTML = TEMPLATE;
        kept = { root, view: new LiveView(root, ctx) };
      }
      container.append(kept.root);
      void kept.view.shown();
      const root = kept.root;
      return () => root.remove();
    },
  };
}

interface ServerSpeed {
  peak_speed_mps: number;
  peak_speed_low_mps: number | null;
  peak_speed_high_mps: number | null;
}

class LiveView {
  private readonly session: LiveSession;
  private athletes: AthletePublic[] = [];
  private readonly uploads = new Map<string, UploadStatus | "gone">();
  private readonly server = new Map<string, ServerSpeed>();
  private rendering = false;
  private again = false;
  /** Remembered wristbands out of range, watched for (their advertisements): stop functions by id. */
  private readonly watching = new Map<string, () => void>();

  constructor(
    private readonly root: HTMLElement,
    private readonly ctx: AppContext,
  ) {
    const implement = el<HTMLInputElement>(root, "implement");
    implement.value = localStorage.getItem("moladis.implement_kg") ?? "2";
    implement.addEventListener("change", () => localStorage.setItem("moladis.implement_kg", implement.value));
    this.session = new LiveSession({
      bindings: storedBindings(),
      ...liveStore({ db: ctx.db, queue: ctx.queue, implement_kg: () => Number(implement.value) || 2 }),
      throwId: captureThrowId,
      peakOf: (s) => {
        const path = pathFromSession(s);
        return path ? peakSpeed_mps(path) : null;
      },
    });
    this.session.on("changed", () => this.render());
    this.session.on("problem", (words) => this.line(words));
    ctx.queue.subscribe(() => void this.refreshUploads());
    el(root, "add-wristband").addEventListener("click", () => void this.addChosen());
    root.addEventListener("change", (event) => this.onChange(event));
    root.addEventListener("click", (event) => this.onClick(event));
    setInterval(() => this.renderLastSeen(), 5000);
  }

  async shown(): Promise<void> {
    el(this.root, "live-login").hidden = this.ctx.user !== null;
    if (!bluetoothAvailable()) {
      const words = el(this.root, "live-no-bluetooth");
      words.hidden = false;
      words.textContent = noBluetoothMessage();
    }
    if (this.ctx.user) this.athletes = (await loadAthletes(this.ctx.db)).athletes;
    this.selfBindAll();
    this.render();
    await this.reconnectRemembered();
  }

  /** An athlete on their own phone: every wristband they connect is theirs. */
  private ownAthlete(): AthletePublic | null {
    if (this.ctx.user?.role !== "athlete") return null;
    return this.athletes.find((a) => a.user_id === this.ctx.user?.id) ?? null;
  }

  private selfBindAll(): void {
    const own = this.ownAthlete();
    if (!own) return;
    for (const w of this.session.wristbands) {
      if (w.binding?.athlete_id !== own.id) this.session.bind(w.id, { athlete_id: own.id, athlete_name: own.name });
    }
  }

  private async addChosen(): Promise<void> {
    this.line("Choose the wristband in the browser's list…");
    try {
      const device = await requestDevice();
      await this.addDevice(device);
    } catch (error) {
      this.line(error instanceof DeviceError && error.code === "cancelled" ? "No wristband chosen." : `No wristband added: ${(error as Error).message}`);
    }
  }

  private async addDevice(device: DeviceLike): Promise<void> {
    if (this.session.has(device.id)) {
      this.line(`${device.name ?? "That wristband"} is already on this page.`);
      return;
    }
    this.line(`Connecting to ${device.name ?? "the wristband"}…`);
    await this.session.add(new BluetoothWristband(device));
    this.watching.get(device.id)?.(); // added (chosen again, or heard): no longer watched for
    this.watching.delete(device.id);
    this.selfBindAll();
    this.line(`${device.name ?? "The wristband"} connected.`);
  }

  /** Wristbands this browser already let the page use (getDevices, where Chrome has it) that
   * were bound before: connected again without the chooser when they are in range. */
  private async reconnectRemembered(): Promise<void> {
    const bt = typeof navigator !== "undefined" ? navigator.bluetooth : undefined;
    if (!bt?.getDevices) return;
    const bound = new Set(storedBindings().deviceIds());
    let devices: BluetoothDevice[];
    try {
      devices = await bt.getDevices();
    } catch {
      return; // the permission backend is not there (older Chrome): the chooser still works
    }
    for (const device of devices.filter((d) => bound.has(d.id) && !this.session.has(d.id))) {
      await this.addDevice(device).catch((error: unknown) => this.watchFor(device, error as Error));
    }
  }

  /** A remembered wristband out of range: connected as soon as it is heard advertising, where the
   * browser can watch for it; otherwise the coach is asked to add it again when it is back. */
  private async watchFor(device: BluetoothDevice, error: Error): Promise<void> {
    const name = device.name ?? "A remembered wristband";
    if (this.watching.has(device.id) || this.session.has(device.id)) return;
    const stop = await watchUntilHeard(device, () => {
      this.watching.delete(device.id);
      void this.addDevice(device).catch((again: unknown) => this.watchFor(device, again as Error));
    });
    if (!stop) {
      this.line(`${name} is not in range yet (${error.message}): add it again when it is.`);
      return;
    }
    this.watching.set(device.id, stop);
    this.line(`${name} is not in range (${error.message}): it connects by itself when it is back.`);
  }

  private onChange(event: Event): void {
    const target = event.target as HTMLSelectElement;
    const athlete = this.athletes.find((a) => String(a.id) === target.value);
    if (!athlete) return;
    const to: Binding = { athlete_id: athlete.id, athlete_name: athlete.name };
    if (target.dataset.role === "bind") this.session.bind(target.dataset.id!, to);
    if (target.dataset.role === "reassign") void this.session.reassign(target.dataset.id!, to).then(() => this.line(`Moved to ${athlete.name}.`), () => {});
  }

  private onClick(event: Event): void {
    const button = (event.target as Element).closest<HTMLButtonElement>("button[data-id]");
    if (!button) return;
    const id = button.dataset.id!;
    if (button.dataset.role === "delete") this.session.delete(id);
    else if (button.dataset.role === "undo") this.session.undo(id);
    else if (button.dataset.role === "reconnect") this.session.reconnectNow(id);
    else if (button.dataset.role === "set-mode") void this.switchMode(id, button.dataset.mode === "continuous" ? "continuous" : "button");
    else if (button.dataset.role === "remove-wristband") this.session.disconnect(id);
  }

  private async switchMode(id: string, mode: "continuous" | "button"): Promise<void> {
    try {
      await this.session.setMode(id, mode);
      this.line(mode === "continuous" ? "Worn mode: the wristband finds each throw by itself." : "Button mode: the wristband takes a throw when its button is pressed.");
    } catch {
      // the session said why (its "problem" line and the wristband's error)
    }
  }

  private line(words: string): void {
    el(this.root, "live-line").textContent = words;
  }

  /** Upload state of each listed throw, and the server's numbers once it has them. */
  private async refreshUploads(): Promise<void> {
    for (const t of this.session.throws) {
      if (t.waiting) continue; // nothing stored yet
      const record = await getThrow(this.ctx.db, t.id);
      const status = record?.status ?? "gone";
      this.uploads.set(t.id, status);
      if (status === "uploaded" && !this.server.has(t.id)) {
        try {
          const detail: ThrowDetail = await call(api.GET("/api/throws/{throw_id}", { params: { path: { throw_id: t.id } } }));
          this.server.set(t.id, { peak_speed_mps: detail.peak_speed_mps, peak_speed_low_mps: detail.peak_speed_low_mps ?? null, peak_speed_high_mps: detail.peak_speed_high_mps ?? null });
        } catch {
          // offline again: the device's number stays until the next try
        }
      }
    }
    this.render();
  }

  private render(): void {
    if (this.rendering) {
      this.again = true;
      return;
    }
    this.rendering = true;
    try {
      // Only what changed is replaced: a select the coach is opening must not be swapped under them.
      setHtml(el(this.root, "wristbands"), this.session.wristbands.map((w) => this.wristbandHtml(w)).join(""));
      this.renderThrows();
      this.renderLastSeen();
    } finally {
      this.rendering = false;
    }
    if (this.again) {
      this.again = false;
      this.render();
    }
  }

  private athleteOptions(selected: number | null, placeholder: string | null): string {
    const first = placeholder ? `<option value="" ${selected === null ? "selected" : ""}>${escapeHtml(placeholder)}</option>` : "";
    return first + this.athletes.map((a) => `<option value="${a.id}" ${a.id === selected ? "selected" : ""}>${escapeHtml(a.name)}</option>`).join("");
  }

  private wristbandHtml(w: WristbandView): string {
    const own = this.ownAthlete();
    const bind = own
      ? `<span data-role="bound-to">Yours: throws go to ${escapeHtml(own.name)}</span>`
      : `<label>Athlete <select data-role="bind" data-id="${escapeHtml(w.id)}" ${this.ctx.user ? "" : "disabled"}>${this.athleteOptions(w.binding?.athlete_id ?? null, "— choose —")}</select></label>`;
    const waiting = !w.binding && (w.captures_held ?? 0) > 0 ? `<p class="error" data-role="unbound-held">${w.captures_held} held: choose the athlete and they come over.</p>` : "";
    const reconnect = w.state === "reconnecting" || w.state === "lost" ? `<button type="button" class="secondary" data-role="reconnect" data-id="${escapeHtml(w.id)}">Reconnect</button>` : "";
    const mode = modeWords(w.mode);
    const other = w.mode === "continuous" ? "button" : "continuous";
    const modeHtml = mode && w.mode
      ? `<span>Mode <span data-role="mode" data-mode="${w.mode}">${escapeHtml(mode)}</span></span>
        <button type="button" class="secondary" data-role="set-mode" data-id="${escapeHtml(w.id)}" data-mode="${other}" ${w.switching_mode || w.state !== "ready" ? "disabled" : ""}>${escapeHtml(modeSwitchWords(w.mode))}</button>`
      : "";
    const vault = [
      w.vault_full ? `<p class="error" data-role="vault-full">${escapeHtml(vaultFullWords(w.binding !== null))}</p>` : "",
      w.storage_error ? `<p class="error" data-role="storage-error">${escapeHtml(STORAGE_ERROR_WORDS)}</p>` : "",
    ].join("");
    return `<li class="live-wristband" data-role="wristband" data-id="${escapeHtml(w.id)}" data-state="${w.state}" data-pulling="${w.pulling}">
      <strong data-role="wristband-name">${escapeHtml(w.name)}</strong> <span class="muted" data-role="wristband-state">${escapeHtml(stateWords(w))}</span>
      ${bind}
      <span>Battery <span data-role="battery">${w.battery_pct === null ? "–" : `${w.battery_pct} %`}</span></span>
      <span>Throws held <span data-role="held" data-held="${w.captures_held ?? ""}" data-capacity="${w.vault_capacity ?? ""}">${heldWords(w.captures_held, w.vault_capacity)}</span></span>
      ${modeHtml}
      <span>Last seen <span data-role="last-seen" data-ms="${w.last_seen_ms ?? ""}"></span></span>
      ${reconnect}
      <button type="button" class="secondary" data-role="remove-wristband" data-id="${escapeHtml(w.id)}">Disconnect</button>
      ${waiting}
      ${vault}
      ${w.error ? `<p class="error" data-role="wristband-error">${escapeHtml(w.error)}</p>` : ""}
    </li>`;
  }

  private renderThrows(): void {
    const throws = this.session.throws;
    // A bound wristband writing a throw it has just measured: its number leads the athlete's list
    // until the held throw's row replaces it (about a quarter second later on the nRF52840).
    const storing = this.session.wristbands.filter((w) => w.binding && w.storing_peak_mps !== null);
    el(this.root, "live-empty").hidden = throws.length + storing.length > 0;
    const groups = new Map<number, { name: string; storing: WristbandView[]; rows: LiveThrow[] }>();
    const groupOf = (id: number, name: string) => {
      const group = groups.get(id) ?? { name, storing: [], rows: [] };
      groups.set(id, group);
      return group;
    };
    for (const w of storing) groupOf(w.binding!.athlete_id, w.binding!.athlete_name).storing.push(w);
    for (const t of throws) groupOf(t.athlete_id, t.athlete_name).rows.push(t);
    setHtml(el(this.root, "athlete-groups"), [...groups.entries()]
      .map(([id, g]) => `<section class="live-athlete" data-role="athlete-group" data-athlete-id="${id}">
        <h3>${escapeHtml(g.name)} <span class="muted">(${g.rows.filter((r) => !r.deleting).length})</span></h3>
        <ol class="live-throws" reversed>${g.storing.map((w) => storingHtml(w)).join("")}${g.rows.map((t) => this.throwHtml(t)).join("")}</ol>
      </section>`)
      .join(""));
  }

  private throwHtml(t: LiveThrow): string {
    const id = escapeHtml(t.id);
    const when = throwTime(t, (ms) => new Date(ms).toLocaleTimeString(undefined, { timeStyle: "medium" }));
    if (t.deleting) {
      return `<li data-role="live-throw" data-id="${id}" data-deleting="true">Deleted the throw ${escapeHtml(when.words)}. <button type="button" data-role="undo" data-id="${id}">Undo</button></li>`;
    }
    const taken = takenWords(t.detected);
    const server = this.server.get(t.id);
    const mps = server?.peak_speed_mps ?? t.device_peak_speed_mps;
    // The server's interval once it has the throw; before, the one the wristband sent (if any).
    const range = server ? rangeWords(server.peak_speed_mps, server) : rangeWords(mps, { peak_speed_low_mps: t.device_peak_low_mps, peak_speed_high_mps: t.device_peak_high_mps });
    const stored = this.uploads.get(t.id) ?? "pending";
    const upload = t.waiting ? "waiting" : stored;
    return `<li data-role="live-throw" data-id="${id}" data-upload="${upload}" data-waiting="${t.waiting}" data-capture-id="${t.capture_id}">
      <time class="muted" data-role="live-time" data-source="${when.source}" data-ms="${when.ms}" datetime="${new Date(when.ms).toISOString()}">${escapeHtml(when.words)}</time>
      ${taken ? `<span class="muted" data-role="live-taken" data-detected="${t.detected}">${escapeHtml(taken)}</span>` : ""}
      <span>${SPEED_HEADLINE} <strong data-role="live-speed" data-value="${mps ?? ""}" data-source="${server ? "server" : "device"}">${escapeHtml(formatSpeed(mps))}</strong></span>
      ${range ? `<span data-role="live-range" data-source="${server ? "server" : "device"}">${escapeHtml(range)}</span>` : ""}
      <span class="muted" data-role="live-upload">${escapeHtml(t.waiting ? WAITING_WORDS : uploadWords(stored))}</span>
      <label>Move to <select data-role="reassign" data-id="${id}">${this.athleteOptions(t.athlete_id, null)}</select></label>
      <button type="button" class="secondary" data-role="delete" data-id="${id}">Delete</button>
      ${server ? `<a href="/throws/${id}" data-link>Open</a>` : ""}
    </li>`;
  }

  private renderLastSeen(): void {
    for (const cell of this.root.querySelectorAll<HTMLElement>("[data-role=last-seen]")) {
      cell.textContent = lastSeenWords(cell.dataset.ms ? Number(cell.dataset.ms) : null, Date.now());
    }
  }
}

/** A throw the wristband has measured and is writing to its flash: its number, not yet a row. */
function storingHtml(w: WristbandView): string {
  const mps = w.storing_peak_mps;
  return `<li data-role="live-storing" data-wristband-id="${escapeHtml(w.id)}" aria-live="polite">
      <span>${SPEED_HEADLINE} <strong data-role="live-speed" data-value="${mps ?? ""}" data-source="device">${escapeHtml(formatSpeed(mps))}</strong></span>
      <span class="muted" data-role="live-upload">${escapeHtml(STORING_WORDS)}</span>
    </li>`;
}

const shownHtml = new WeakMap<HTMLElement, string>();

function setHtml(host: HTMLElement, html: string): void {
  if (shownHtml.get(host) === html) return;
  shownHtml.set(host, html);
  host.innerHTML = html;
}

function stateWords(w: WristbandView): string {
  if (w.pulling) return "sending a throw…";
  switch (w.state) {
    case "connecting": return "connecting…";
    case "ready": return "connected";
    case "transferring": return "sending a throw…";
    case "reconnecting": return "out of range: reconnecting by itself";
    case "lost": return "out of range: still trying";
    case "idle": return "disconnected";
  }
}

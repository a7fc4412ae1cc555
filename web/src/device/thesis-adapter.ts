// The thesis device (SPEC §8) as a device adapter: it sends 20 ASCII bytes per sample with no
// sequence numbers, no end marker and no commands, so a throw is over when the notifications stop
// for `idle_ms`. The adapter turns that stream into one capture log per throw; the page only
// shows what it emits.
import { Emitter } from "../app/emitter";
import { legacyCaptureLog, type LegacyLink } from "./legacy-link";

export const THESIS_IDLE_MS = 1500; // quiet means done: the device has nothing else to say so

export type ThesisEvents = {
  /** Samples received so far in the current throw. */
  progress: number;
  /** A whole throw: the §8 capture log of what arrived. */
  capture: Uint8Array;
  disconnected: undefined;
};

/** The slice of LegacyLink the adapter uses (a test passes its own). */
export type ThesisLink = Pick<LegacyLink, "on" | "disconnect" | "name">;

export class ThesisAdapter extends Emitter<ThesisEvents> {
  private values: Uint8Array[] = [];
  private timer: ReturnType<typeof setTimeout> | null = null;
  private readonly offs: (() => void)[];

  constructor(
    readonly link: ThesisLink,
    private readonly idle_ms = THESIS_IDLE_MS,
  ) {
    super();
    this.offs = [
      link.on("data", (value) => this.onValue(value)),
      link.on("disconnected", () => this.emit("disconnected", undefined)),
    ];
  }

  get name(): string {
    return this.link.name;
  }

  close(): void {
    for (const off of this.offs.splice(0)) off();
    if (this.timer) clearTimeout(this.timer);
    this.timer = null;
    this.values = [];
    this.link.disconnect();
  }

  private onValue(value: Uint8Array): void {
    this.values.push(value);
    this.emit("progress", this.values.length);
    if (this.timer) clearTimeout(this.timer);
    this.timer = setTimeout(() => this.finish(), this.idle_ms);
  }

  private finish(): void {
    this.timer = null;
    const values = this.values;
    this.values = [];
    if (values.length > 0) this.emit("capture", legacyCaptureLog(values));
  }
}

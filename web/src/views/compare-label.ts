// What a screen reader says for a history row's compare checkbox: which throw it selects (its
// date, implement and peak speed), not just "tick for comparison" on every row. The time has
// seconds: two throws of one minute can share implement and speed to 0.01 m/s (two 21 m/s
// throws both reconstructed to 20.99 did in the e2e run), and a capture alone lasts 6 s.
import { escapeHtml } from "../app/dom";
import { formatSpeed } from "../app/speed-format";

function capturedAt(iso: string): string {
  const d = new Date(iso);
  return Number.isNaN(d.getTime()) ? iso : d.toLocaleString(undefined, { dateStyle: "medium", timeStyle: "medium" });
}

export interface ComparableThrow {
  captured_at: string;
  implement_kg: number;
  peak_speed_mps: number;
}

export function compareLabel(t: ComparableThrow): string {
  return `Compare the throw of ${capturedAt(t.captured_at)}, ${t.implement_kg} kg, ${formatSpeed(t.peak_speed_mps)}`;
}

/** The same, escaped for an HTML attribute. */
export function compareLabelAttr(t: ComparableThrow): string {
  return escapeHtml(compareLabel(t));
}

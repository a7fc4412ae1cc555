// What a screen reader says for a history row's compare checkbox: which throw it selects (its
// date, implement and peak speed), not just "tick for comparison" on every row.
import { escapeHtml, fmt, fmtDate } from "../app/dom";

export interface ComparableThrow {
  captured_at: string;
  implement_kg: number;
  peak_speed_mps: number;
}

export function compareLabel(t: ComparableThrow): string {
  return `Compare the throw of ${fmtDate(t.captured_at)}, ${t.implement_kg} kg, ${fmt(t.peak_speed_mps, 2, "m/s")}`;
}

/** The same, escaped for an HTML attribute. */
export function compareLabelAttr(t: ComparableThrow): string {
  return escapeHtml(compareLabel(t));
}

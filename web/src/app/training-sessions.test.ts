import { expect, it } from "vitest";
import type { ThrowPublic } from "../api/client";
import { groupBySession, localDate, sessionLabel, throwNumbers, type SessionPublic } from "./training-sessions";

const session = (id: number, date: string, place: string): SessionPublic => ({ id, squad_id: 1, date, place, notes: "", is_demo: false, created_at: `${date}T09:00:00Z` });
const nine = (date: string) => new Date(`${date}T09:00:00Z`).toLocaleTimeString(undefined, { hour: "2-digit", minute: "2-digit" });
const row = (id: string, session_id: number | null) => ({ id, session_id }) as ThrowPublic;

it("history groups throws by session, newest group first, the list's order kept inside", () => {
  const throws = [row("a", 2), row("b", null), row("c", 2), row("d", 1), row("e", null)]; // newest first
  const groups = groupBySession(throws, [session(1, "2026-12-01", "Track"), session(2, "2026-12-15", "")]);
  expect(groups.map((g) => [g.session_id, g.title, g.rows.map((r) => r.id)])).toEqual([
    [2, `Session 2026-12-15 · started ${nine("2026-12-15")}`, ["a", "c"]],
    [null, "Not in a session", ["b", "e"]],
    [1, "Session 2026-12-01 · Track", ["d"]],
  ]);
});

it("a new session is dated in the coach's own calendar day", () => {
  expect(localDate(new Date(2026, 11, 6, 23, 30))).toBe("2026-12-06");
});

it("names sessions by place or start time, no two alike", () => {
  const a = session(1, "2026-12-23", "");
  const b = { ...session(2, "2026-12-23", ""), created_at: "2026-12-23T15:30:00Z" };
  const c = session(3, "2026-12-23", "Track 2");
  const d = { ...session(4, "2026-12-23", "Track 2"), created_at: "2026-12-23T16:00:00Z" };
  const e = session(5, "2026-12-23", "Track 2"); // same place, same start minute as c
  const all = [a, b, c, d, e];
  const labels = all.map((s) => sessionLabel(s, all));
  expect(new Set(labels).size).toBe(5);
  expect(labels[0]).toBe(`2026-12-23 · started ${nine("2026-12-23")}`);
  expect(labels[2]).toBe(`2026-12-23 · Track 2 · ${nine("2026-12-23")} (1)`);
  expect(sessionLabel(c, [c])).toBe("2026-12-23 · Track 2");
});

it("numbers throws within their session by capture time", () => {
  const t = (id: string, session_id: number | null, captured_at: string) => ({ id, session_id, captured_at }) as ThrowPublic;
  const numbers = throwNumbers([t("x", 1, "2026-12-23T10:05:00Z"), t("y", 1, "2026-12-23T10:01:00Z"), t("z", null, "2026-12-23T10:00:00Z"), t("w", 2, "2026-12-23T09:00:00Z")]);
  expect([numbers.get("y"), numbers.get("x"), numbers.get("z"), numbers.get("w")]).toEqual([1, 2, undefined, 1]);
});

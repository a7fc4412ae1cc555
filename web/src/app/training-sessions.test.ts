import { expect, it } from "vitest";
import type { ThrowPublic } from "../api/client";
import { groupBySession, localDate, type SessionPublic } from "./training-sessions";

const session = (id: number, date: string, place: string): SessionPublic => ({ id, squad_id: 1, date, place, notes: "", is_demo: false, created_at: `${date}T09:00:00Z` });
const row = (id: string, session_id: number | null) => ({ id, session_id }) as ThrowPublic;

it("history groups throws by session, newest group first, the list's order kept inside", () => {
  const throws = [row("a", 2), row("b", null), row("c", 2), row("d", 1), row("e", null)]; // newest first
  const groups = groupBySession(throws, [session(1, "2026-12-01", "Track"), session(2, "2026-12-15", "")]);
  expect(groups.map((g) => [g.session_id, g.title, g.rows.map((r) => r.id)])).toEqual([
    [2, "Session 2026-12-15", ["a", "c"]],
    [null, "Not in a session", ["b", "e"]],
    [1, "Session 2026-12-01 · Track", ["d"]],
  ]);
});

it("a new session is dated in the coach's own calendar day", () => {
  expect(localDate(new Date(2026, 11, 6, 23, 30))).toBe("2026-12-06");
});

// Training sessions for the save form: the squad's sessions from the server (kept for offline
// use), and the coach's last athlete and session, remembered on this phone.
import { api, call, type Schemas, type ThrowPublic } from "../api/client";
import { kvGet, kvSet, type ThrowDb } from "../storage/throw-db";

export type SessionPublic = Schemas["SessionPublic"];

const LAST_ATHLETE_KEY = "moladis.last_athlete_id";
const LAST_SESSION_KEY = "moladis.last_session_id";

export async function loadSessions(db: ThrowDb): Promise<{ sessions: SessionPublic[]; offline: boolean }> {
  try {
    const sessions = await call(api.GET("/api/sessions"));
    await kvSet(db, "sessions", sessions);
    return { sessions, offline: false };
  } catch {
    return { sessions: (await kvGet<SessionPublic[]>(db, "sessions")) ?? [], offline: true };
  }
}

/** Today's date as the server's `date` field wants it, in the coach's own time zone. */
export function localDate(now = new Date()): string {
  const pad = (n: number) => String(n).padStart(2, "0");
  return `${now.getFullYear()}-${pad(now.getMonth() + 1)}-${pad(now.getDate())}`;
}

export async function createSession(db: ThrowDb, squad_id: number, place: string): Promise<SessionPublic> {
  const created = await call(api.POST("/api/sessions", { body: { squad_id, date: localDate(), place, notes: "" } }));
  const cached = (await kvGet<SessionPublic[]>(db, "sessions")) ?? [];
  await kvSet(db, "sessions", [created, ...cached]);
  return created;
}

function startTime(s: SessionPublic): string {
  const d = new Date(s.created_at);
  return Number.isNaN(d.getTime()) ? "" : d.toLocaleTimeString(undefined, { hour: "2-digit", minute: "2-digit" });
}

/** A session's name: its date with its place, or the time it was made when it has no place;
 * among `all` no two read alike (the time is added, then a number). Issue 23: two sessions of
 * one day were both "Session 2026-12-23". */
export function sessionLabel(s: SessionPublic, all: readonly SessionPublic[] = []): string {
  const base = (x: SessionPublic, withTime: boolean) => `${x.date} · ${x.place ? `${x.place}${withTime ? ` · ${startTime(x)}` : ""}` : `started ${startTime(x)}`}`;
  const plain = base(s, false);
  const twins = all.filter((x) => x.id !== s.id && base(x, false) === plain);
  if (twins.length === 0) return plain;
  const timed = base(s, true);
  const sameTime = all.filter((x) => base(x, true) === timed).sort((a, b) => a.id - b.id);
  return sameTime.length > 1 ? `${timed} (${sameTime.findIndex((x) => x.id === s.id) + 1})` : timed;
}

export function rememberChoice(athleteId: number, sessionId: number | null): void {
  localStorage.setItem(LAST_ATHLETE_KEY, String(athleteId));
  localStorage.setItem(LAST_SESSION_KEY, sessionId === null ? "" : String(sessionId));
}

export function lastChoice(): { athleteId: number | null; sessionId: number | null } {
  const a = Number(localStorage.getItem(LAST_ATHLETE_KEY) || NaN);
  const s = Number(localStorage.getItem(LAST_SESSION_KEY) || NaN);
  return { athleteId: Number.isInteger(a) ? a : null, sessionId: Number.isInteger(s) ? s : null };
}

/** Each throw's number within its session for this list (1 = the first thrown), by capture time. */
export function throwNumbers(throws: readonly ThrowPublic[]): Map<string, number> {
  const out = new Map<string, number>();
  const bySession = new Map<number, ThrowPublic[]>();
  for (const t of throws) if (t.session_id !== null) bySession.set(t.session_id, [...(bySession.get(t.session_id) ?? []), t]);
  for (const rows of bySession.values()) {
    [...rows].sort((a, b) => a.captured_at.localeCompare(b.captured_at) || a.id.localeCompare(b.id)).forEach((t, i) => out.set(t.id, i + 1));
  }
  return out;
}

/** Throws by training session, each group in the list's order (newest first), groups ordered by
 * their newest throw; throws without a session form their own group. */
export function groupBySession(throws: readonly ThrowPublic[], sessions: readonly SessionPublic[]): { session_id: number | null; title: string; rows: ThrowPublic[] }[] {
  const groups = new Map<number | null, ThrowPublic[]>();
  for (const t of throws) {
    const rows = groups.get(t.session_id) ?? [];
    rows.push(t);
    groups.set(t.session_id, rows);
  }
  return [...groups.entries()].map(([session_id, rows]) => {
    const session = sessions.find((s) => s.id === session_id);
    const title = session_id === null ? "Not in a session" : session ? `Session ${sessionLabel(session, sessions)}` : `Session ${session_id}`;
    return { session_id, title, rows };
  });
}

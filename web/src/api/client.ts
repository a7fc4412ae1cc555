// The server's API, typed from its OpenAPI document (schema.d.ts, generated; see
// scripts/api-types.ts). Every call goes through openapi-fetch; the session cookie authenticates.
import createClient, { type Middleware } from "openapi-fetch";
import type { components, paths } from "./schema";

export type Schemas = components["schemas"];
export type UserPublic = Schemas["UserPublic"];
export type AthletePublic = Schemas["AthletePublic"];
export type SquadPublic = Schemas["SquadPublic"];
export type ThrowPublic = Schemas["ThrowPublic"];
export type ThrowDetail = Schemas["ThrowDetail"];
export type TrajectoryArrays = Schemas["TrajectoryArrays"];
export type AthleteTrends = Schemas["AthleteTrends"];
export type SquadComparison = Schemas["SquadComparison"];

// The session is an HttpOnly, SameSite=Strict cookie the server sets at login (path /api): page
// scripts never see the token, so an injected script cannot carry it off, and the browser keeps
// it across reloads, which an offline PWA needs (a token kept in memory would be lost on every
// reload at the field, with no network to log in again). Unsafe methods carry the CSRF header,
// which the server requires with the cookie and a cross-site page cannot send.
// What is kept here is only a non-secret marker (when the session ends), so the app knows
// offline whether to show the login page: server/moladis/app/README.md, "Access".
const SESSION_KEY = "moladis.session_expires_ms";
export const CSRF_HEADER = "X-MOLADIS-CSRF";

export function hasSession(now_ms: number = Date.now()): boolean {
  try {
    const expires = Number(localStorage.getItem(SESSION_KEY));
    return Number.isFinite(expires) && expires > now_ms;
  } catch {
    return false;
  }
}

export function setSession(expires_in_s: number | null, now_ms: number = Date.now()): void {
  try {
    if (expires_in_s === null) localStorage.removeItem(SESSION_KEY);
    else localStorage.setItem(SESSION_KEY, String(now_ms + expires_in_s * 1000));
  } catch {
    // storage unavailable (private mode): the cookie still works while online
  }
}

/** @deprecated kept for callers written before the cookie session: a marker, never a token. */
export function getToken(): string | null {
  return hasSession() ? "session-cookie" : null;
}

/** @deprecated `setToken(null)` ends the session (here and on the server); use endSession. */
export function setToken(token: string | null): void {
  if (token === null) void endSession();
}

/** Forgets the session here and asks the server to drop the cookie (best effort: offline, the
 * cookie simply expires). */
export async function endSession(): Promise<void> {
  setSession(null);
  try {
    await fetch(`${typeof location === "undefined" ? "http://localhost" : location.origin}/api/auth/logout`, {
      method: "POST",
      headers: { [CSRF_HEADER]: "1" },
      credentials: "same-origin",
    });
  } catch {
    // offline
  }
}

const auth: Middleware = {
  onRequest({ request }) {
    request.headers.set(CSRF_HEADER, "1");
    return request;
  },
};

// Same origin as the page (the server serves the app); unit tests import this without a page.
export const api = createClient<paths>({ baseUrl: typeof location === "undefined" ? "http://localhost" : location.origin });
api.use(auth);

/** A failed call, with the server's short message (FastAPI `detail`). */
export class ApiError extends Error {
  override readonly name = "ApiError";
  constructor(
    readonly status: number,
    message: string,
    readonly body: unknown,
  ) {
    super(message);
  }
}

export function detailOf(body: unknown, status: number): string {
  if (body && typeof body === "object" && "detail" in body) {
    const detail = (body as { detail: unknown }).detail;
    if (typeof detail === "string") return detail;
    return JSON.stringify(detail);
  }
  return `HTTP ${status}`;
}

/** Unwraps an openapi-fetch result: the data, or an ApiError with the server's message. */
export async function call<T>(promise: Promise<{ data?: T; error?: unknown; response: Response }>): Promise<T> {
  const { data, error, response } = await promise;
  if (error !== undefined || !response.ok) throw new ApiError(response.status, detailOf(error, response.status), error);
  return data as T;
}

export async function login(email: string, password: string): Promise<void> {
  const result = await call(
    api.POST("/api/auth/token", {
      body: { username: email, password, grant_type: "password", scope: "" },
      bodySerializer: (body) => new URLSearchParams(Object.entries(body).map(([k, v]) => [k, String(v ?? "")])),
      headers: { "Content-Type": "application/x-www-form-urlencoded" },
    }),
  );
  // The cookie came with the answer; the token in the body is for API clients and is not kept.
  setSession(result.expires_in_s);
}

/** CSV downloads are fetched (the session cookie goes along) and saved as a blob. */
export async function downloadCsv(path: string, filename: string): Promise<void> {
  const response = await fetch(path, { credentials: "same-origin" });
  if (!response.ok) throw new ApiError(response.status, detailOf(await response.json().catch(() => null), response.status), null);
  const url = URL.createObjectURL(await response.blob());
  const a = document.createElement("a");
  a.href = url;
  a.download = filename;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10_000);
}

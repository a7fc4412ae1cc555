// The server's API, typed from its OpenAPI document (schema.d.ts, generated; see
// scripts/api-types.ts). Every call goes through openapi-fetch with the bearer token.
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

const TOKEN_KEY = "moladis.token";

export function getToken(): string | null {
  try {
    return localStorage.getItem(TOKEN_KEY);
  } catch {
    return null;
  }
}

export function setToken(token: string | null): void {
  if (token === null) localStorage.removeItem(TOKEN_KEY);
  else localStorage.setItem(TOKEN_KEY, token);
}

const auth: Middleware = {
  onRequest({ request }) {
    const token = getToken();
    if (token) request.headers.set("Authorization", `Bearer ${token}`);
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
  setToken(result.access_token);
}

/** CSV downloads need the bearer token, so they are fetched and saved as a blob. */
export async function downloadCsv(path: string, filename: string): Promise<void> {
  const token = getToken();
  const response = await fetch(path, { headers: token ? { Authorization: `Bearer ${token}` } : {} });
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

// The access token never reaches page storage: login keeps only the session's end time (the
// token travels as the server's HttpOnly cookie), and every call carries the CSRF header.
import { beforeEach, expect, it, vi } from "vitest";

const store = new Map<string, string>();
const memoryStorage = {
  getItem: (k: string) => store.get(k) ?? null,
  setItem: (k: string, v: string) => void store.set(k, v),
  removeItem: (k: string) => void store.delete(k),
};
const TOKEN = "eyJhbGciOiJIUzI1NiJ9.secret-token-body.signature";
const seen: Request[] = [];

// openapi-fetch keeps the fetch it finds when the client is created: stub first, then import.
vi.stubGlobal("localStorage", memoryStorage);
vi.stubGlobal("fetch", async (input: Request) => {
  seen.push(input);
  return new Response(JSON.stringify({ access_token: TOKEN, token_type: "bearer", expires_in_s: 60 }), {
    status: 200,
    headers: { "Content-Type": "application/json" },
  });
});
const { CSRF_HEADER, api, hasSession, login, setSession } = await import("./client");

beforeEach(() => {
  store.clear();
  seen.length = 0;
});

it("login keeps a session marker, not the token", async () => {
  expect(hasSession()).toBe(false);
  await login("c@example.org", "pw");
  expect(hasSession()).toBe(true);
  for (const value of store.values()) expect(value).not.toContain(TOKEN);
  expect(hasSession(Date.now() + 61_000)).toBe(false); // the marker ends with the cookie
  setSession(null);
  expect(hasSession()).toBe(false);
});

it("every API call sends the CSRF header and no Authorization header", async () => {
  await api.GET("/api/users/me");
  const request = seen.at(-1)!;
  expect(request.headers.get(CSRF_HEADER)).toBe("1");
  expect(request.headers.get("Authorization")).toBeNull();
});

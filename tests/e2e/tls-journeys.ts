// The HTTPS journeys (issue 11): the main browser journey once through Debian's caddy
// (`tls internal`, the repo's deploy/moladis-site.caddy) in front of the server, and once against
// `moladis serve --tls` (its own CA). Chromium trusts each round's CA through an NSS database
// and reaches a real host name that a resolver rule maps to 127.0.0.1, so the secure context
// comes from HTTPS, not from the loopback exception. Each round also checks the service worker,
// and that the login limiter sees the real client address whatever X-Forwarded-For claims.
import { spawnSync } from "node:child_process";
import { mkdtempSync, readFileSync, rmSync } from "node:fs";
import { hostname, tmpdir } from "node:os";
import { join } from "node:path";
import { browserExtras, login, openBrowser } from "./lib/browser";
import { expect, expectEqual, results, runTest, waitFor } from "./lib/harness";
import { freePort, MOLADIS, ROOT, sqliteDatabase, type MoladisServer } from "./lib/server";
import { accessLogClients, https, moladisServe, nssHome, startCaddy, TlsApi, type Child } from "./lib/tls";
import { seedWorld, specs, withBrowser, type World } from "./specs";

const ATTACKER = "127.0.0.5"; // a second loopback address: another client on the network
const FORGED = "203.0.113.9"; // what the attacker claims to be (RFC 5737 documentation range)
const LOGIN_MAX_ATTEMPTS = "3";

interface Round {
  tag: string;
  base: string; // https://<name>:<port>, the name mapped to 127.0.0.1 for Chromium and the tests
  name: string;
  ca: string;
  server: Child; // the process whose access log shows the client address the server resolved
  viaProxy: boolean;
  env: Record<string, string>;
}

function createUser(env: Record<string, string>, email: string, password: string, role: string, name: string): number {
  const r = spawnSync(MOLADIS, ["users", "create", "--email", email, "--password", password, "--role", role, "--name", name], { env: { ...process.env, ...env }, encoding: "utf8" });
  if (r.status !== 0) throw new Error(`users create ${email} failed (${r.status}): ${r.stderr}`);
  return Number(/\(id (\d+)\)/.exec(r.stdout)?.[1]);
}

/** The same users, squad and throws as specs.ts's seed(), through HTTPS. */
function seedOverTls(round: Round, measurements: Record<string, number>): Promise<World> {
  // The journey reads `server.base` and `server.logs()` only; the API client verifies with the round's CA.
  const server = { base: round.base, logs: () => round.server.logs() } as unknown as MoladisServer;
  return seedWorld(server, (...user) => createUser(round.env, ...user),
    (email, password) => TlsApi.loginTls(round.base, round.ca, email, password), measurements, round.tag);
}

/** Without the NSS database the same page is refused: the trust is what the other tests rely on. */
async function untrustedIsRefused(round: Round): Promise<void> {
  const saved = browserExtras.env;
  const bareHome = mkdtempSync(join(tmpdir(), "moladis-e2e-bare-home-"));
  browserExtras.env = { HOME: bareHome };
  const session = await openBrowser(`${round.tag}-untrusted`);
  try {
    const error = await session.page.goto(`${round.base}/capture`).then(() => "", (e: Error) => e.message);
    expect(error.includes("ERR_CERT_AUTHORITY_INVALID"), `without the CA, Chromium refuses the page: got ${error || "a page"}`);
  } finally {
    await session.close();
    browserExtras.env = saved;
    rmSync(bareHome, { recursive: true, force: true });
  }
}

function secureContextTest(round: Round): () => Promise<void> {
  return async () => {
    await untrustedIsRefused(round);
    await trustedPage(round);
  };
}

function trustedPage(round: Round): Promise<void> {
  return withBrowser(`${round.tag}-secure`, async ({ page }) => {
    const response = await page.goto(`${round.base}/capture`);
    expect(response !== null && response.status() === 200, `the capture page over HTTPS: ${response?.status()}`);
    const hsts = response!.headers()["strict-transport-security"];
    if (round.viaProxy) expectEqual(hsts, "max-age=31536000", "HSTS on the proxy's page response");
    const state = await page.evaluate(() => ({ secure: window.isSecureContext, protocol: location.protocol, host: location.hostname }));
    expectEqual(state, { secure: true, protocol: "https:", host: round.name }, "secure context over HTTPS on a non-loopback name");
    const script = await waitFor("a registered, active service worker", () => page.evaluate(async () => {
      const registration = await navigator.serviceWorker.getRegistration();
      return registration?.active?.scriptURL ?? null;
    }), 20_000);
    expectEqual(script, `${round.base}/sw.js`, "service worker script");
    if (round.viaProxy) {
      const health = await https(`${round.base}/api/health`, { ca: round.ca });
      expectEqual(health.headers["strict-transport-security"], "max-age=31536000", "HSTS on the proxy's API response");
      const html = await https(`${round.base}/capture`, { ca: round.ca });
      const asset = /src="(\/assets\/[^"]+\.js)"/.exec(html.body)?.[1];
      expect(asset, `a script asset in the page: ${html.body.slice(0, 300)}`);
      const js = await https(`${round.base}${asset}`, { ca: round.ca, headers: { "Accept-Encoding": "zstd, gzip" } });
      expect(js.status === 200 && ["zstd", "gzip"].includes(String(js.headers["content-encoding"])), `the proxy compresses ${asset}: ${js.status} ${js.headers["content-encoding"]}`);
    }
  });
}

/** A client at another address fails logins while claiming, in X-Forwarded-For, first a made-up
 * address and then the coach's own; the server (its access log: request.client.host, what the
 * limiter counts) sees the attacker's real address every time, throttles it, and the coach,
 * whose browser also sends a forged header, still logs in. */
function realClientTest(round: Round, w: World): () => Promise<void> {
  return async () => {
    const attempt = (claimed: string) => https(`${round.base}/api/auth/token`, {
      ca: round.ca, method: "POST", localAddress: ATTACKER,
      headers: { "Content-Type": "application/x-www-form-urlencoded", "X-Forwarded-For": claimed },
      body: new URLSearchParams({ username: w.ana.email, password: "not-her-password", grant_type: "password" }).toString(),
    });
    expectEqual((await attempt(FORGED)).status, 401, "a wrong password");
    let throttled = 0;
    for (let i = 0; i < 60 && throttled === 0; i++) if ((await attempt("127.0.0.1")).status === 429) throttled = i + 2;
    expect(throttled > 0, "the attacker's failed logins are throttled (429) within 60 attempts");
    await withBrowser(`${round.tag}-real-client`, async ({ page }) => {
      await page.context().setExtraHTTPHeaders({ "X-Forwarded-For": "203.0.113.77" });
      await login(page, round.base, w.coach.email, w.coach.password); // not locked out by the attacker
    });
    await new Promise((r) => setTimeout(r, 300)); // the access log line follows the response
    const lines = accessLogClients(round.server.logs(), "POST", "/api/auth/token");
    const clients = new Set(lines.map((l) => l.client));
    expect(!clients.has(FORGED) && !clients.has("203.0.113.77"), `a forged X-Forwarded-For reached the server as the client: ${[...clients]}`);
    const attacker = lines.filter((l) => l.client === ATTACKER);
    expect(attacker.length >= throttled, `the attacker's ${throttled} attempts logged from ${ATTACKER}: ${JSON.stringify(lines)}`);
    expect(attacker.some((l) => l.status === 429), `the 429 went to ${ATTACKER}: ${JSON.stringify(lines)}`);
    expect(lines.some((l) => l.client === "127.0.0.1" && l.status === 200), `the coach's login from 127.0.0.1 succeeded: ${JSON.stringify(lines)}`);
  };
}

async function runRound(kind: string, start: () => Promise<{ round: Round; close: () => Promise<void> }>, measurements: Record<string, number>, only: string[] | null): Promise<void> {
  console.log(`\n== ${kind} ==`);
  let opened: { round: Round; close: () => Promise<void> } | null = null;
  let home = "";
  try {
    opened = await start();
    const { round } = opened;
    home = nssHome(round.ca);
    browserExtras.args = [`--host-resolver-rules=MAP ${round.name} 127.0.0.1`];
    browserExtras.env = { HOME: home };
    const world = await seedOverTls(round, measurements);
    const main = specs(world)[0]!; // the main journey: connect, capture, path, upload, history, trend
    const tests: [string, () => Promise<void>][] = [
      [`${kind} secure context and service worker${round.viaProxy ? ", HSTS and compression from the proxy" : ""}`, secureContextTest(round)],
      [main[0], main[1]],
      [`${kind} the login limiter sees the real client, not X-Forwarded-For`, realClientTest(round, world)],
    ];
    for (const [name, fn] of tests) {
      if (only && !only.some((o) => name.includes(o))) continue;
      const ok = await runTest(name, fn);
      if (!ok) console.log(`    server log (tail):\n${round.server.logs().split("\n").slice(-15).join("\n")}`);
    }
  } catch (error) {
    results.push({ name: `${kind}: set-up`, ok: false, ms: 0, error: String(error) });
    console.log(`  set-up FAILED: ${(error as Error).stack ?? error}`);
  } finally {
    browserExtras.args = [];
    browserExtras.env = {};
    if (home) rmSync(home, { recursive: true, force: true });
    await opened?.close();
  }
}

const baseEnv = (dataEnv: Record<string, string>) => ({ ...dataEnv, MOLADIS_WEB_DIST: join(ROOT, "web/dist"), MOLADIS_LOGIN_MAX_ATTEMPTS: LOGIN_MAX_ATTEMPTS });

/** The server behind caddy, which it trusts (and only it) for X-Forwarded-For. */
async function behindCaddy(): Promise<{ round: Round; close: () => Promise<void> }> {
  const db = sqliteDatabase();
  const env = { ...baseEnv(db.env), MOLADIS_TRUSTED_PROXIES: "127.0.0.1" };
  const port = await freePort();
  const server = moladisServe(port, env);
  await server.waitUntil("/api/health", async () => (await fetch(`http://127.0.0.1:${port}/api/health`)).ok);
  const name = "field.moladis.test";
  const proxyPort = await freePort();
  const caddy = await startCaddy(name, proxyPort, `127.0.0.1:${port}`).catch(async (e: unknown) => {
    await server.stop();
    throw e;
  });
  return {
    round: { tag: "tls-caddy", base: `https://${name}:${proxyPort}`, name, ca: caddy.rootCa, server, viaProxy: true, env },
    close: async () => {
      await caddy.close();
      await server.stop();
      await db.close();
    },
  };
}

/** `moladis serve --tls`, reached by this machine's host name (in its certificate). */
async function serveTls(): Promise<{ round: Round; close: () => Promise<void> }> {
  const db = sqliteDatabase();
  const env = baseEnv(db.env);
  const port = await freePort();
  const server = moladisServe(port, env, ["--tls"]);
  const caPath = join(db.env.MOLADIS_DATA_DIR!, "tls/ca.pem");
  const name = hostname().toLowerCase();
  let ca = "";
  await server.waitUntil("/api/health over HTTPS", async () => {
    ca = readFileSync(caPath, "utf8");
    return (await https(`https://${name}:${port}/api/health`, { ca })).status === 200;
  });
  return {
    round: { tag: "tls-serve", base: `https://${name}:${port}`, name, ca, server, viaProxy: false, env },
    close: async () => {
      await server.stop();
      await db.close();
    },
  };
}

export async function tlsRounds(measurements: Record<string, number>, only: string[] | null): Promise<void> {
  await runRound("tls-caddy", behindCaddy, measurements, only);
  await runRound("tls-serve", serveTls, measurements, only);
}

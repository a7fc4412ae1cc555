// The pieces of the HTTPS journeys: `moladis serve` (plain or --tls) with its access log kept,
// Debian's caddy with `tls internal` in front of it, an NSS database that makes Chromium trust a
// CA, and an HTTPS client that verifies against that CA alone (and can pick its source address).
import { execFileSync, spawn, type ChildProcess } from "node:child_process";
import { existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from "node:fs";
import { request as httpsRequestRaw } from "node:https";
import type { IncomingHttpHeaders } from "node:http";
import type { LookupFunction } from "node:net";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { Api, MOLADIS, ROOT, STARTUP_WAIT_MS } from "./server";

export interface Reply {
  status: number;
  headers: IncomingHttpHeaders;
  body: string;
}

export interface HttpsOptions {
  ca: string;
  method?: string;
  headers?: Record<string, string>;
  body?: string;
  /** Source address of the connection (any 127.x.y.z works on Linux loopback). */
  localAddress?: string;
}

/** Every host name goes to 127.0.0.1: the journeys use real names (so the certificate's names
 * are checked) but talk to loopback only. */
const toLoopback: LookupFunction = (_hostname, options, callback) => {
  if ((options as { all?: boolean }).all) (callback as unknown as (e: null, a: { address: string; family: number }[]) => void)(null, [{ address: "127.0.0.1", family: 4 }]);
  else callback(null, "127.0.0.1", 4);
};

export function https(url: string, options: HttpsOptions): Promise<Reply> {
  return new Promise((resolve, reject) => {
    const req = httpsRequestRaw(url, {
      method: options.method ?? "GET",
      headers: options.headers,
      ca: options.ca, // only this CA: no system store, no rejectUnauthorized=false
      lookup: toLoopback,
      localAddress: options.localAddress,
      agent: false,
    }, (res) => {
      const chunks: Buffer[] = [];
      res.on("data", (c: Buffer) => chunks.push(c));
      res.on("end", () => resolve({ status: res.statusCode ?? 0, headers: res.headers, body: Buffer.concat(chunks).toString("utf8") }));
    });
    req.on("error", reject);
    req.setTimeout(15_000, () => req.destroy(new Error(`${url}: no answer in 15 s`)));
    if (options.body !== undefined) req.write(options.body);
    req.end();
  });
}

/** The Api of lib/server.ts over HTTPS with one CA (Node's fetch cannot be given a CA). */
export class TlsApi extends Api {
  constructor(base: string, private readonly ca: string, token = "") {
    super(base, token);
  }

  static async loginTls(base: string, ca: string, email: string, password: string): Promise<TlsApi> {
    const r = await https(`${base}/api/auth/token`, {
      ca, method: "POST", headers: { "Content-Type": "application/x-www-form-urlencoded" },
      body: new URLSearchParams({ username: email, password, grant_type: "password" }).toString(),
    });
    if (r.status !== 200) throw new Error(`login ${email}: expected 200, got ${r.status} ${r.body}`);
    return new TlsApi(base, ca, (JSON.parse(r.body) as { access_token: string }).access_token);
  }

  protected override async send(url: string, init: { method: string; headers: Record<string, string>; body?: string }): Promise<{ status: number; text: string }> {
    const r = await https(url, { ca: this.ca, ...init });
    return { status: r.status, text: r.body };
  }
}

const running = new Set<ChildProcess>();
process.on("exit", () => running.forEach((c) => c.kill("SIGKILL")));

/** A child process whose output is kept (the server's access log, caddy's log). */
export class Child {
  private output = "";
  readonly proc: ChildProcess;

  constructor(readonly name: string, command: string, args: string[], env: Record<string, string>) {
    this.proc = spawn(command, args, { env: { ...process.env, ...env }, stdio: ["ignore", "pipe", "pipe"] });
    this.proc.stdout!.on("data", (c: Buffer) => (this.output += c.toString()));
    this.proc.stderr!.on("data", (c: Buffer) => (this.output += c.toString()));
    running.add(this.proc);
    this.proc.once("exit", () => running.delete(this.proc));
  }

  logs(): string {
    return this.output;
  }

  async waitUntil(what: string, ready: () => Promise<boolean>, timeout_ms = STARTUP_WAIT_MS): Promise<void> {
    const deadline = Date.now() + timeout_ms;
    for (;;) {
      if (this.proc.exitCode !== null) throw new Error(`${this.name} exited with ${this.proc.exitCode}:\n${this.output}`);
      if (await ready().catch(() => false)) return;
      if (Date.now() > deadline) throw new Error(`${this.name}: ${what} not within ${timeout_ms / 1000} s:\n${this.output}`);
      await new Promise((r) => setTimeout(r, 150));
    }
  }

  async stop(): Promise<void> {
    if (this.proc.exitCode !== null) return;
    const exited = new Promise((r) => this.proc.once("exit", r));
    this.proc.kill("SIGTERM");
    const timer = setTimeout(() => this.proc.kill("SIGKILL"), 10_000);
    await exited;
    clearTimeout(timer);
  }
}

/** `moladis serve` on 127.0.0.1 with uvicorn's access log (one line per request, with the
 * client address the server resolved: what the login limiter reads). */
export function moladisServe(port: number, env: Record<string, string>, extraArgs: string[] = []): Child {
  return new Child(`moladis serve :${port}`, MOLADIS, ["serve", "--host", "127.0.0.1", "--port", String(port), "--log-level", "info", ...extraArgs], env);
}

/** The client addresses of the access-log lines for `method path` (uvicorn: `HOST:PORT - "POST /p HTTP/1.1" 401`). */
export function accessLogClients(log: string, method: string, path: string): { client: string; status: number }[] {
  const out: { client: string; status: number }[] = [];
  const escaped = path.replace(/[.*+?^${}()|[\]\\]/g, "\\$&");
  const re = new RegExp(`(\\S+):\\d+ - "${method} ${escaped} HTTP/[\\d.]+" (\\d{3})`, "g");
  for (const m of log.matchAll(re)) out.push({ client: m[1]!.replace(/^\[|\]$/g, ""), status: Number(m[2]) });
  return out;
}

export interface Caddy {
  child: Child;
  rootCa: string;
  close(): Promise<void>;
}

/** Debian's caddy, `tls internal` for `name` on 127.0.0.1:`port`, the repo's site snippet in front
 * of `upstream`; its own data dir, no admin endpoint, nothing installed into system trust. */
export async function startCaddy(name: string, port: number, upstream: string): Promise<Caddy> {
  const dir = mkdtempSync(join(tmpdir(), "moladis-e2e-caddy-"));
  const config = join(dir, "Caddyfile");
  writeFileSync(config, `{
	admin off
	skip_install_trust
	auto_https disable_redirects
	storage file_system ${join(dir, "data")}
	servers {
		protocols h1 h2
	}
}

https://${name}:${port} {
	bind 127.0.0.1
	tls internal
	import ${join(ROOT, "deploy/moladis-site.caddy")}
}
`);
  const env = { MOLADIS_UPSTREAM: upstream, HOME: dir, XDG_DATA_HOME: join(dir, "xdg-data"), XDG_CONFIG_HOME: join(dir, "xdg-config") };
  const child = new Child(`caddy :${port}`, "caddy", ["run", "--config", config, "--adapter", "caddyfile"], env);
  const rootPath = join(dir, "data/pki/authorities/local/root.crt");
  await child.waitUntil("its local CA", async () => existsSync(rootPath));
  const rootCa = readFileSync(rootPath, "utf8");
  await child.waitUntil("an HTTPS answer from /api/health", async () => (await https(`https://${name}:${port}/api/health`, { ca: rootCa })).status === 200);
  return {
    child,
    rootCa,
    close: async () => {
      await child.stop();
      rmSync(dir, { recursive: true, force: true });
    },
  };
}

/** A HOME whose NSS database (where Chromium on Linux looks: ~/.pki/nssdb) trusts `caPem` for
 * TLS servers: Chromium then treats that CA's certificates as valid, with no flag that skips checks. */
export function nssHome(caPem: string): string {
  const home = mkdtempSync(join(tmpdir(), "moladis-e2e-home-"));
  const db = join(home, ".pki/nssdb");
  mkdirSync(db, { recursive: true });
  writeFileSync(join(home, "ca.pem"), caPem);
  execFileSync("certutil", ["-N", "-d", `sql:${db}`, "--empty-password"], { stdio: "pipe" });
  execFileSync("certutil", ["-A", "-d", `sql:${db}`, "-n", "moladis-e2e-ca", "-t", "C,,", "-i", join(home, "ca.pem")], { stdio: "pipe" });
  return home;
}

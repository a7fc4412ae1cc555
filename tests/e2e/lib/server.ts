// The real server (`moladis serve`) on a free port, against SQLite or a throwaway PostgreSQL;
// and the users, squad and athletes the tests log in as.
import { spawn, spawnSync, type ChildProcess } from "node:child_process";
import { mkdtempSync, rmSync } from "node:fs";
import { createServer } from "node:net";
import { tmpdir } from "node:os";
import { join, resolve } from "node:path";

export const ROOT = resolve(import.meta.dirname, "../../..");
export const MOLADIS = join(ROOT, ".venv/bin/moladis");
export const PYTHON = join(ROOT, ".venv/bin/python");
/** How long a child server (moladis serve, caddy) may take to answer at start-up. */
export const STARTUP_WAIT_MS = 90_000;

export function freePort(): Promise<number> {
  return new Promise((res, rej) => {
    const srv = createServer();
    srv.unref();
    srv.on("error", rej);
    srv.listen(0, "127.0.0.1", () => {
      const address = srv.address();
      const port = typeof address === "object" && address ? address.port : 0;
      srv.close(() => res(port));
    });
  });
}

export interface Database {
  kind: "sqlite" | "postgresql";
  env: Record<string, string>;
  close(): Promise<void>;
}

export function sqliteDatabase(): Database {
  const dir = mkdtempSync(join(tmpdir(), "moladis-e2e-sqlite-"));
  return {
    kind: "sqlite",
    env: { MOLADIS_DATA_DIR: dir },
    close: async () => rmSync(dir, { recursive: true, force: true }),
  };
}

/** Starts tests/e2e/pg_cluster.py (the server tests' cluster helper) and waits for its URL. */
export async function postgresDatabase(): Promise<Database> {
  const dir = mkdtempSync(join(tmpdir(), "moladis-e2e-pg-"));
  const child = spawn(PYTHON, [join(ROOT, "tests/e2e/pg_cluster.py")], { stdio: ["pipe", "pipe", "inherit"] });
  const url = await new Promise<string>((res, rej) => {
    let out = "";
    child.stdout.on("data", (chunk: Buffer) => {
      out += chunk.toString();
      const line = out.split("\n")[0];
      if (out.includes("\n") && line) res((JSON.parse(line) as { url: string }).url);
    });
    child.on("exit", (code) => rej(new Error(`pg_cluster.py exited with ${code} before printing a URL`)));
  });
  return {
    kind: "postgresql",
    env: { MOLADIS_DATABASE_URL: url, MOLADIS_SECRET_KEY: "e2e-secret-key-of-at-least-32-characters!", MOLADIS_DATA_DIR: dir },
    close: async () => {
      const exited = new Promise((r) => child.once("exit", r));
      child.stdin.end();
      await exited;
      rmSync(dir, { recursive: true, force: true });
    },
  };
}

// Servers still running when the runner exits (a crash, a timeout) are killed with it.
const running = new Set<ChildProcess>();
process.on("exit", () => running.forEach((c) => c.kill("SIGKILL")));
for (const signal of ["SIGINT", "SIGTERM"] as const) {
  process.on(signal, () => {
    console.log(`e2e: ${signal}, stopping`);
    console.log("0 passed, 1 failed");
    process.exit(1);
  });
}

export class MoladisServer {
  private child: ChildProcess | null = null;
  private output = "";

  constructor(
    readonly db: Database,
    readonly port: number,
  ) {}

  get base(): string {
    return `http://127.0.0.1:${this.port}`;
  }

  private env(): NodeJS.ProcessEnv {
    return { ...process.env, ...this.db.env, MOLADIS_WEB_DIST: join(ROOT, "web/dist"), MOLADIS_LOGIN_MAX_ATTEMPTS: "1000" };
  }

  async start(): Promise<void> {
    if (this.child && this.child.exitCode === null) return; // already running
    this.output = "";
    const child = spawn(MOLADIS, ["serve", "--host", "127.0.0.1", "--port", String(this.port)], { env: this.env(), stdio: ["ignore", "pipe", "pipe"] });
    child.stdout!.on("data", (c: Buffer) => (this.output += c.toString()));
    child.stderr!.on("data", (c: Buffer) => (this.output += c.toString()));
    this.child = child;
    running.add(child);
    child.once("exit", () => running.delete(child));
    // A readiness wait, not a timing check: a cold `moladis serve` (imports, migrations) took over
    // 30 s at load 11 on this machine, so the wait is generous and the error says what it waited for.
    const deadline = Date.now() + STARTUP_WAIT_MS;
    for (;;) {
      if (child.exitCode !== null) throw new Error(`moladis serve exited with ${child.exitCode}:\n${this.output}`);
      try {
        const r = await fetch(`${this.base}/api/health`);
        if (r.ok) return;
      } catch {
        // not listening yet
      }
      if (Date.now() > deadline) throw new Error(`moladis serve did not answer /api/health in ${STARTUP_WAIT_MS / 1000} s:\n${this.output}`);
      await new Promise((r) => setTimeout(r, 150));
    }
  }

  async stop(): Promise<void> {
    const child = this.child;
    if (!child || child.exitCode !== null) return;
    const exited = new Promise((r) => child.once("exit", r));
    child.kill("SIGTERM");
    const timer = setTimeout(() => child.kill("SIGKILL"), 10_000);
    await exited;
    clearTimeout(timer);
    this.child = null;
  }

  logs(): string {
    return this.output;
  }

  /** `moladis users create`; returns the new user's id. */
  createUser(email: string, password: string, role: string, name: string): number {
    const r = spawnSync(MOLADIS, ["users", "create", "--email", email, "--password", password, "--role", role, "--name", name], { env: this.env(), encoding: "utf8" });
    if (r.status !== 0) throw new Error(`users create ${email} failed (${r.status}): ${r.stderr}`);
    const id = /\(id (\d+)\)/.exec(r.stdout)?.[1];
    if (!id) throw new Error(`users create printed no id: ${r.stdout}`);
    return Number(id);
  }
}

/** A thin API client for the tests' own checks (what the server really stored). */
export class Api {
  constructor(
    readonly base: string,
    private token = "",
  ) {}

  static async login(base: string, email: string, password: string): Promise<Api> {
    const post = () => fetch(`${base}/api/auth/token`, {
      method: "POST",
      headers: { "Content-Type": "application/x-www-form-urlencoded" },
      body: new URLSearchParams({ username: email, password, grant_type: "password" }),
    });
    // Node's fetch reuses a kept-alive socket the server may have just closed (e.g. after a
    // spawnSync blocked this process past uvicorn's 5 s keep-alive) and does not retry a POST:
    // "fetch failed" before any answer. A login is safe to send again once.
    const r = await post().catch((error: unknown) => {
      if (error instanceof TypeError && error.message === "fetch failed") return post();
      throw error;
    });
    if (!r.ok) throw new Error(`login ${email}: expected 200, got ${r.status} ${await r.text()}`);
    return new Api(base, ((await r.json()) as { access_token: string }).access_token);
  }

  /** The transport: plain fetch here; TlsApi (lib/tls.ts) sends over HTTPS with its own CA. */
  protected async send(url: string, init: { method: string; headers: Record<string, string>; body?: string }): Promise<{ status: number; text: string }> {
    let r: Response;
    try {
      r = await fetch(url, init);
    } catch (error) {
      // uvicorn closes a kept-alive connection idle for 5 s; on a loaded machine the next
      // request (after a slow devsim run) can race that close. Every request the tests send
      // is safe to repeat (uploads are idempotent by UUID), so one retry on a fresh socket.
      if ((error as { cause?: { code?: string } }).cause?.code !== "UND_ERR_SOCKET") throw error;
      r = await fetch(url, init);
    }
    return { status: r.status, text: await r.text() };
  }

  async request<T = unknown>(method: string, path: string, body?: unknown): Promise<{ status: number; body: T }> {
    const r = await this.send(`${this.base}${path}`, {
      method,
      headers: { Authorization: `Bearer ${this.token}`, ...(body === undefined ? {} : { "Content-Type": "application/json" }) },
      body: body === undefined ? undefined : JSON.stringify(body),
    });
    const text = r.text;
    let parsed: unknown = text;
    try {
      parsed = JSON.parse(text);
    } catch {
      // CSV and HTML stay text
    }
    return { status: r.status, body: parsed as T };
  }

  async get<T = unknown>(path: string): Promise<T> {
    const r = await this.request<T>("GET", path);
    if (r.status !== 200) throw new Error(`GET ${path}: expected 200, got ${r.status} ${JSON.stringify(r.body)}`);
    return r.body;
  }

  async post<T = unknown>(path: string, body: unknown, expected = [200, 201]): Promise<T> {
    const r = await this.request<T>("POST", path, body);
    if (!expected.includes(r.status)) throw new Error(`POST ${path}: expected ${expected.join("/")}, got ${r.status} ${JSON.stringify(r.body)}`);
    return r.body;
  }
}

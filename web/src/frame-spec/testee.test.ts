/** The conformance testee as CI runs it: tests/conformance/testee-ts over stdin/stdout. */

import { spawn } from "node:child_process";
import { readFileSync } from "node:fs";
import { resolve } from "node:path";
import { describe, expect, it } from "vitest";

import { REPO_ROOT, SPEC_DIR } from "./test-support.js";

const TESTEE = resolve(REPO_ROOT, "tests/conformance/testee-ts");
const vector = (name: string) =>
  JSON.parse(readFileSync(resolve(SPEC_DIR, "vectors", `${name}.json`), "utf8")) as { hex: string; expect_line: string };

/** Starts the testee; `ask` writes one line and resolves with the next output line. */
function start(args: string[] = []) {
  const child = spawn(TESTEE, args, { stdio: ["pipe", "pipe", "inherit"] });
  let buffered = "";
  const waiting: Array<(line: string) => void> = [];
  child.stdout.setEncoding("utf8");
  child.stdout.on("data", (chunk: string) => {
    buffered += chunk;
    let nl: number;
    while ((nl = buffered.indexOf("\n")) >= 0) {
      const line = buffered.slice(0, nl);
      buffered = buffered.slice(nl + 1);
      waiting.shift()?.(line);
    }
  });
  const ask = (line: string) =>
    new Promise<string>((resolveLine) => {
      waiting.push(resolveLine);
      child.stdin.write(line + "\n");
    });
  const close = () => new Promise<number | null>((done) => {
    child.on("close", done);
    child.stdin.end();
  });
  return { ask, close };
}

describe("tests/conformance/testee-ts", () => {
  it("answers each line before stdin closes (streams)", async () => {
    const t = start();
    const a = vector("log_one_sample_mtu23");
    expect(await t.ask(a.hex)).toBe(a.expect_line);
    expect(await t.ask(`log:${a.hex.toUpperCase()}`)).toBe(a.expect_line);
    expect(await t.ask("")).toBe('{"error":"empty_log","offset":0,"ok":false}');
    expect(await t.ask("status:")).toBe('{"error":"bad_length","offset":0,"ok":false}');
    expect(await t.ask(`${a.hex}\r`)).toBe('{"error":"bad_hex","offset":0,"ok":false}');
    expect(await t.ask("abc")).toBe('{"error":"bad_hex","offset":0,"ok":false}');
    expect(await t.ask("frame:00")).toBe('{"error":"bad_hex","offset":0,"ok":false}');
    expect(await t.ask("00 00")).toBe('{"error":"bad_hex","offset":0,"ok":false}');
    const c = vector("command_set_time");
    expect(await t.ask(`command:${c.hex}`)).toBe(c.expect_line);
    expect(await t.close()).toBe(0);
  }, 30_000);

  it("--encode turns a canonical session into the hex log", async () => {
    const t = start(["--encode"]);
    for (const name of ["log_header_maxima", "log_complete_capture"]) {
      const v = vector(name);
      const session = v.expect_line.slice('{"ok":true,"session":'.length, -1);
      expect(await t.ask(`{"session":${session}}`)).toBe(v.hex);
    }
    const v = vector("log_one_sample_mtu23");
    const session = v.expect_line.slice('{"ok":true,"session":'.length, -1);
    const at242 = await t.ask(`{"chunk_bytes":242,"session":${session}}`);
    expect(at242).toMatch(/^[0-9a-f]+$/);
    expect(at242.length).toBeLessThan(v.hex.length);
    expect(await t.ask('{"session":{}}')).toMatch(/"error":"bad_field"/);
    expect(await t.close()).toBe(0);
  }, 30_000);
});

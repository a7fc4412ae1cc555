// MOLADIS browser tests: the built web app served by the real server, on SQLite and then on
// PostgreSQL, driven in Debian's Chromium with a fake navigator.bluetooth that replays the
// firmware device simulator's notifications. Last line: "N passed, N failed".
import { mkdirSync, rmSync, writeFileSync } from "node:fs";
import { join } from "node:path";
import { ARTIFACTS } from "./lib/browser";
import { flaky, results, runTest } from "./lib/harness";
import { freePort, MoladisServer, postgresDatabase, sqliteDatabase, type Database } from "./lib/server";
import { a11ySpecs } from "./a11y-specs";
import { chartSpecs } from "./chart-specs";
import { saveNextSpecs } from "./save-next-specs";
import { coachSpecs } from "./specs-coach";
import { deliverySpecs } from "./delivery-specs";
import { highgSpecs } from "./highg-specs";
import { liveSpecs } from "./live-specs";
import { onceSpecs, seed, specs } from "./specs";
import { fieldOnceSpecs, fieldSpecs } from "./specs-field";
import { tlsRounds } from "./tls-journeys";
import { videoSpecs } from "./video-specs";

// Comma-separated substrings of test names, for working on a few tests.
const only = process.env.E2E_ONLY ? process.env.E2E_ONLY.split(",") : null;
// "tls": the HTTPS journeys (tls-journeys.ts), through caddy and against `moladis serve --tls`.
const databases = (process.env.E2E_DATABASES ?? "sqlite,postgresql,tls").split(",");

async function round(kind: string, makeDb: () => Promise<Database>, withOnce: boolean, measurements: Record<string, number>): Promise<void> {
  console.log(`\n== ${kind} ==`);
  let db: Database | null = null;
  let server: MoladisServer | null = null;
  try {
    db = await makeDb();
    server = new MoladisServer(db, await freePort());
    await server.start();
    const world = await seed(server);
    world.tag = kind;
    world.measurements = measurements;
    const tests = [
      ...specs(world), ...fieldSpecs(world),
      ...(withOnce ? [...onceSpecs(world), ...fieldOnceSpecs(world), ...deliverySpecs(world), ...highgSpecs(world), ...videoSpecs(world), ...coachSpecs(world), ...liveSpecs(world), ...chartSpecs(world), ...saveNextSpecs(world), ...a11ySpecs(world)] : []),
    ];
    for (const [name, fn] of tests) {
      if (only && !only.some((o) => name.includes(o))) continue;
      const ok = await runTest(name, fn);
      if (!ok) console.log(`    server log (tail):\n${server.logs().split("\n").slice(-15).join("\n")}`);
    }
  } catch (error) {
    results.push({ name: `${kind}: set-up`, ok: false, ms: 0, error: String(error) });
    console.log(`  set-up FAILED: ${(error as Error).stack ?? error}${(error as Error).cause ? `\n    cause: ${String((error as Error).cause)}` : ""}`);
    if (server) console.log(`    server log (tail):\n${server.logs().split("\n").slice(-25).join("\n")}`);
  } finally {
    await server?.stop();
    await db?.close();
  }
}

async function main(): Promise<number> {
  const started = Date.now();
  rmSync(ARTIFACTS, { recursive: true, force: true }); // no screenshots left from an earlier run
  const measurements: Record<string, number> = {};
  if (databases.includes("sqlite")) await round("sqlite", async () => sqliteDatabase(), true, measurements);
  if (databases.includes("postgresql")) await round("postgresql", postgresDatabase, !databases.includes("sqlite"), measurements);
  if (databases.includes("tls")) await tlsRounds(measurements, only);
  mkdirSync(ARTIFACTS, { recursive: true });
  writeFileSync(join(ARTIFACTS, "measurements.json"), JSON.stringify(measurements, null, 2));
  writeFileSync(join(ARTIFACTS, "results.json"), JSON.stringify(results, null, 2));
  console.log("\nmeasurements (reported, not asserted):");
  for (const [k, v] of Object.entries(measurements)) console.log(`  ${k.padEnd(42)} ${v}`);
  if (flaky.length > 0) {
    console.log(`\nflaky (timed out once, passed on the second run): ${flaky.length}`);
    for (const f of flaky) console.log(`  ${f.name}\n    first run: ${f.firstError}`);
  }
  const passed = results.filter((r) => r.ok).length;
  const failed = results.length - passed;
  console.log(`\ne2e: ${((Date.now() - started) / 1000).toFixed(0)} s, screenshots in test-artifacts/e2e/`);
  console.log(`${passed} passed, ${failed} failed`);
  return failed === 0 && passed > 0 ? 0 : 1;
}

main().then((code) => process.exit(code), (error: unknown) => {
  console.error(error);
  console.log("0 passed, 1 failed");
  process.exit(1);
});

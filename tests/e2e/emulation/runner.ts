// The capture page on Chromium's own Web Bluetooth (BluetoothEmulation): the built web app served
// by the real server (SQLite), one fresh Chromium per scenario. Last line: "N passed, N failed";
// exit 77 (skipped, never counted as passed) when this Chromium has no BluetoothEmulation domain.
import { mkdirSync, writeFileSync } from "node:fs";
import { join } from "node:path";
import { ARTIFACTS } from "../lib/browser";
import { flaky, results, runTest } from "../lib/harness";
import { freePort, MoladisServer, sqliteDatabase } from "../lib/server";
import { devsim } from "../lib/devsim";
import { seed } from "../specs";
import { emulationMissing } from "./bench";
import { emulatedLiveSpecs } from "./live-specs";
import { emulatedSpecs } from "./specs";
import { gattTableFromSpec } from "./gatt-table";

const only = process.env.E2E_ONLY ? process.env.E2E_ONLY.split(",") : null;
export const SKIPPED = 77;

async function main(): Promise<number> {
  const started = Date.now();
  const missing = await emulationMissing();
  if (missing) {
    console.log(`bt-emulated: SKIPPED: /usr/bin/chromium has no usable BluetoothEmulation domain (${missing}); the fake-bluetooth suite (tests/e2e/run.sh) still runs`);
    console.log("0 passed, 0 failed, all skipped");
    return SKIPPED;
  }
  const db = sqliteDatabase();
  const server = new MoladisServer(db, await freePort());
  const measurements: Record<string, number | string> = {};
  try {
    // seed() uploads devsim(11..13): made first, because `moladis simulate` can take longer than
    // uvicorn's 5 s keep-alive on a busy machine and the API client's next request then meets a
    // closed connection ("other side closed"). The scenarios' own capture too.
    for (const s of [11, 12, 13, 3, 71, 72]) devsim(s);
    await server.start();
    const world = await seed(server).catch((error: unknown) => {
      throw new Error(`seeding the server failed: ${(error as Error).message}\nserver log (tail):\n${server.logs().split("\n").slice(-20).join("\n")}`);
    });
    world.tag = "bt-emulated";
    for (const [name, fn] of [...emulatedSpecs(world, measurements), ...emulatedLiveSpecs(world, measurements, gattTableFromSpec())]) {
      if (only && !only.some((o) => name.includes(o))) continue;
      const ok = await runTest(name, fn);
      if (!ok) console.log(`    server log (tail):\n${server.logs().split("\n").slice(-8).join("\n")}`);
    }
  } finally {
    await server.stop();
    await db.close();
  }
  mkdirSync(ARTIFACTS, { recursive: true });
  writeFileSync(join(ARTIFACTS, "bt-emulated-measurements.json"), JSON.stringify(measurements, null, 2));
  console.log("\nmeasured through Chromium's emulated adapter (reported, not asserted):");
  for (const [k, v] of Object.entries(measurements)) console.log(`  ${k.padEnd(58)} ${v}`);
  if (flaky.length > 0) {
    console.log(`\nflaky (timed out once, passed on the second run): ${flaky.length}`);
    for (const f of flaky) console.log(`  ${f.name}\n    first run: ${f.firstError}`);
  }
  const passed = results.filter((r) => r.ok).length;
  const failed = results.length - passed;
  console.log(`\nbt-emulated: ${((Date.now() - started) / 1000).toFixed(0)} s`);
  console.log(`${passed} passed, ${failed} failed`);
  return failed === 0 && passed > 0 ? 0 : 1;
}

main().then((code) => process.exit(code), (error: unknown) => {
  console.error(error);
  console.log("0 passed, 1 failed");
  process.exit(1);
});

// Issue 21 in the browser: a fake camera whose frames carry their own number, the page's
// simulated device, the real server. Throws are saved with clips (online, and offline then
// online), the sync error is measured against an independent observer of the same camera and
// printed, the throw page plays the clip in step with the chart and the path and seeks by
// range request, another tenant's clip is refused, and a clip goes with its throw.
import { existsSync, readdirSync } from "node:fs";
import { join } from "node:path";
import type { Page } from "playwright-core";
import { browserExtras, login, screenshot } from "./lib/browser";
import { Api } from "./lib/server";
import { expect, expectEqual, waitFor } from "./lib/harness";
import { DECODE_SOURCE, fakeCameraArgs, makeCounterY4m, startObserver, truthWall_ms, type Observed } from "./lib/fake-camera";
import { saveThrow, transferDone, withBrowser, type World } from "./specs";

const SYNC_TARGET_MS = 33; // one frame at 30 fps

declare global {
  interface Window {
    /** web/src/video/camera-panel.ts: each clip the capture page kept. */
    moladisClips?: { id: string; offset_s: number; duration_s: number; bytes: number; sync_method: string }[];
  }
}

async function withCamera(args: string[], fn: () => Promise<void>): Promise<void> {
  const saved = browserExtras.args;
  browserExtras.args = [...saved, ...args];
  try {
    await fn();
  } finally {
    browserExtras.args = saved;
  }
}

async function cameraOn(page: Page): Promise<void> {
  await page.check("[data-role=camera-on]");
  await waitFor("the camera recording", async () => (await page.getAttribute("[data-role=camera-status]", "data-state")) === "on", 20_000);
}

async function throwWithClip(page: Page, count: number): Promise<void> {
  await page.click("[data-role=start-capture]");
  await transferDone(page);
  await waitFor(`clip ${count} kept`, () => page.evaluate((n) => (window.moladisClips?.length ?? 0) >= n, count), 20_000);
}

interface Meta { offset_s: number; duration_s: number; frame_rate_hz: number; sync_method: string; size_bytes: number }
interface Detail { id: string; peak_time_s: number; captured_at: string }

/** On the throw page: arms a wait for the next frame the clip presents (call before the seek),
 * then `shownFrame` gives its number (read from its pixels) and its presentation time
 * (requestVideoFrameCallback's mediaTime). */
async function armFrame(page: Page, selector = "[data-role=clip]"): Promise<void> {
  await page.evaluate(`(() => {
    ${DECODE_SOURCE}
    const v = document.querySelector(${JSON.stringify(selector)});
    window.__nextFrame = new Promise((resolve, reject) => {
      const timer = setTimeout(() => reject(new Error("no frame presented within 8 s of the seek")), 8000);
      window.__frameTimer = timer;
      v.requestVideoFrameCallback((_now, m) => { clearTimeout(timer); resolve({ n: window.__decodeCounter(v), media_s: m.mediaTime, current_s: v.currentTime }); });
    });
  })()`);
}

async function shownFrame(page: Page): Promise<{ n: number; media_s: number; current_s: number }> {
  return page.evaluate("window.__nextFrame") as Promise<{ n: number; media_s: number; current_s: number }>;
}

async function seekBySlider(page: Page, fraction: number): Promise<void> {
  await page.evaluate((f) => {
    const s = document.querySelector<HTMLInputElement>("[data-role=slider]")!;
    s.value = String(Math.round(f * 1000));
    s.dispatchEvent(new Event("input"));
  }, fraction);
  await page.waitForFunction(() => document.querySelector<HTMLVideoElement>("[data-role=clip]")!.seeking === false);
}

export function videoSpecs(w: World): [string, () => Promise<void>][] {
  const file = makeCounterY4m();
  const errors: number[] = [];
  const ids: string[] = [];
  let observed: Observed = [];
  let skipped = 0;
  let outside = 0; // slider moments outside the clip: its edge frame, checked apart
  const mediaDir = () => join(w.server.db.env.MOLADIS_DATA_DIR!, "media", "throws");

  return [
    ["video: throws saved with clips (online, then offline-then-online), sync error measured on the throw page", () => withCamera(fakeCameraArgs(file), () => withBrowser("video-capture", async ({ page, context }) => {
      await login(page, w.server.base, w.coach.email, w.coach.password);
      await page.goto(`${w.server.base}/capture`);
      await startObserver(page);
      await cameraOn(page);
      await page.click("[data-role=simulate]");
      await page.waitForSelector("[data-role=device-panel][data-connected=moladis]");
      await throwWithClip(page, 1);
      await saveThrow(page, w.ana.name, "48.0", "");
      // the second throw while the server cannot be reached: the throw and its clip wait on the phone
      await context.setOffline(true);
      await page.click("[data-role=save-form] [data-role=save-next]").catch(() => {}); // fold the first away if it is still shown
      await throwWithClip(page, 2);
      await saveThrow(page, w.ana.name, "49.5", "");
      // a clip carries its throw's UUID
      ids.push(...(await page.evaluate(() => (window.moladisClips ?? []).map((c) => c.id))));
      expectEqual(new Set(ids).size, 2, "distinct throws with a clip");
      const waiting = await page.evaluate(async () => new Promise<number>((resolve) => {
        const open = indexedDB.open("moladis-clips");
        open.onsuccess = () => {
          const req = open.result.transaction("clips").objectStore("clips").count();
          req.onsuccess = () => resolve(req.result);
        };
      }));
      expect(waiting >= 1, `the offline throw's clip waits in IndexedDB (found ${waiting})`);
      await context.setOffline(false);
      const metas: Meta[] = [];
      for (const id of ids) metas.push(await waitFor(`clip of ${id} on the server`, async () => {
        const r = await w.coachApi.request<Meta[]>("GET", `/api/throws/${id}/videos`);
        return r.status === 200 ? r.body[0] : null;
      }, 30_000));
      const clips = await page.evaluate(() => window.moladisClips ?? []);
      for (const [k, m] of metas.entries()) {
        expectEqual(m.sync_method, "set_time", `clip ${k + 1} tied by`);
        expect(m.duration_s > 2 && m.duration_s < 15, `clip ${k + 1} spans the throw: ${m.duration_s} s`);
        expect(Math.abs(m.offset_s - clips[k]!.offset_s) < 1e-9, `clip ${k + 1} offset as recorded: ${m.offset_s} vs ${clips[k]!.offset_s}`);
      }
      observed = (await page.evaluate("window.__observed")) as Observed;
      expect(observed.length > 100, `the observer saw the camera: ${observed.length} frames`);

      // The throw page: the clip beside the path and the chart, on the capture's time axis.
      const ranges: { status: number; range: string }[] = [];
      page.on("response", (r) => {
        if (r.url().endsWith("/video")) ranges.push({ status: r.status(), range: r.request().headers()["range"] ?? "" });
      });
      for (const [k, id] of ids.entries()) {
        const detail = await w.coachApi.get<Detail>(`/api/throws/${id}`);
        const start_wall_ms = Date.parse(detail.captured_at);
        await page.goto(`${w.server.base}/throws/${id}`);
        await page.waitForSelector("[data-role=video-panel] video");
        await page.waitForSelector("[data-role=chart] .main-svg", { timeout: 20_000 });
        await page.waitForFunction(() => document.querySelector<HTMLVideoElement>("[data-role=clip]")!.readyState >= 2, undefined, { timeout: 15_000 });
        const samples: [string, () => Promise<void>][] = [
          ["jump to release", () => page.click("[data-role=jump-release]")],
          ...[0.2, 0.35, 0.5, 0.65, 0.8].map((f): [string, () => Promise<void>] => [`slider at ${f * 100} %`, () => seekBySlider(page, f)]),
          ["chart click 0.2 s after release", () => page.evaluate((t) => (document.querySelector("[data-role=chart]") as unknown as { emit(e: string, d: unknown): void }).emit("plotly_click", { points: [{ x: t }] }), detail.peak_time_s + 0.2)],
          ["frame forward", () => page.click("[data-role=frame-forward]")],
          ["frame back", () => page.click("[data-role=frame-back]")],
        ];
        for (const [what, act] of samples) {
          await armFrame(page);
          await act();
          await page.waitForFunction(() => !document.querySelector<HTMLVideoElement>("[data-role=clip]")!.seeking);
          // a slider moment outside the clip (it covers only the motion) shows the clip's first or
          // last frame, which may be the frame already shown, so no new frame need be presented
          const clamped = await page.evaluate(() => {
            const v = document.querySelector<HTMLVideoElement>("[data-role=clip]")!;
            const side = document.querySelector<HTMLElement>("[data-role=video-panel]")!.dataset.clamped ?? "";
            if (side) clearTimeout((window as unknown as { __frameTimer: number }).__frameTimer);
            return { side, current_s: v.currentTime, duration_s: v.duration, label: document.querySelector("[data-role=video-time]")!.textContent ?? "" };
          });
          if (clamped.side) {
            const edge_s = clamped.side === "end" ? clamped.duration_s : 0;
            expect(Math.abs(clamped.current_s - edge_s) < 1e-3, `${what}: outside the clip, so at its ${clamped.side} (${edge_s} s): at ${clamped.current_s} s`);
            expect(clamped.label.includes(clamped.side === "end" ? "after the clip ends" : "before the clip starts"), `${what}: the panel says the moment is outside the clip: "${clamped.label}"`);
            console.log(`      throw ${k + 1} ${what.padEnd(34)} outside the clip (${clamped.side}): shows its ${clamped.side === "end" ? "last" : "first"} frame, not counted`);
            outside++;
            continue;
          }
          const shown = await shownFrame(page);
          const claim_wall_ms = start_wall_ms + (shown.media_s + metas[k]!.offset_s) * 1000;
          const truth = truthWall_ms(observed, shown.n, claim_wall_ms);
          // the observer's <video> misses frames on a loaded machine: a frame it never saw cannot be checked
          if (truth === null) {
            skipped++;
            console.log(`      throw ${k + 1} ${what.padEnd(34)} frame ${String(shown.n).padStart(4)} not seen by the observer: not counted`);
            continue;
          }
          const error_ms = claim_wall_ms - truth;
          errors.push(error_ms);
          console.log(`      throw ${k + 1} ${what.padEnd(34)} frame ${String(shown.n).padStart(4)} clip ${shown.media_s.toFixed(3)} s  error ${error_ms.toFixed(1)} ms`);
          // the chart's cursor and the path's slider follow the video
          const cursor = Number(await page.getAttribute("[data-role=chart]", "data-cursor"));
          const t_s = shown.current_s + metas[k]!.offset_s;
          expect(Math.abs(cursor - t_s) < 0.002, `${what}: chart cursor at ${cursor} s, video at ${t_s} s`);
        }
        // playing at 0.5x moves the cursor along
        await page.click("[data-rate='0.5']");
        await page.click("[data-role=jump-release]"); // the release is ~1 s before the clip's end
        await page.waitForFunction(() => !document.querySelector<HTMLVideoElement>("[data-role=clip]")!.seeking);
        const before = Number(await page.getAttribute("[data-role=chart]", "data-cursor"));
        await page.click("[data-role=video-play]");
        await page.waitForTimeout(600);
        await page.click("[data-role=video-play]");
        await page.waitForFunction(() => document.querySelector<HTMLVideoElement>("[data-role=clip]")!.paused);
        const after = Number(await page.getAttribute("[data-role=chart]", "data-cursor"));
        const rate = await page.evaluate(() => document.querySelector<HTMLVideoElement>("[data-role=clip]")!.playbackRate);
        expectEqual(rate, 0.5, "playback rate after 0.5x");
        expect(after > before + 0.1, `the cursor moved with the video while playing: ${before} -> ${after}`);
        const inStep = await page.evaluate(() => document.querySelector<HTMLVideoElement>("[data-role=clip]")!.currentTime);
        expect(Math.abs(after - (inStep + metas[k]!.offset_s)) < 0.002, `after playing, the cursor (${after} s) is where the video is (${inStep + metas[k]!.offset_s} s)`);
        const slider = Number(await page.inputValue("[data-role=slider]"));
        expect(slider > 0 && slider < 1000, `the path's replay slider follows the video: ${slider}`);
        if (k === 0) await screenshot(page, "video-throw-page");
      }
      const partial = ranges.filter((r) => r.status === 206 && r.range.startsWith("bytes="));
      expect(partial.length > 0, `the <video> read the clip by range requests (206): ${JSON.stringify(ranges.slice(0, 6))}`);

      // compare: both clips, aligned at release
      const a = await w.coachApi.get<Detail>(`/api/throws/${ids[0]}`);
      const b = await w.coachApi.get<Detail>(`/api/throws/${ids[1]}`);
      await page.goto(`${w.server.base}/throws/${ids[0]}?compare=${ids[1]}`);
      await page.waitForSelector("[data-role=clip-compared]");
      await page.waitForFunction(() => document.querySelector<HTMLVideoElement>("[data-role=clip-compared]")!.readyState >= 2, undefined, { timeout: 15_000 });
      await page.click("[data-role=jump-release]");
      await page.waitForFunction(() => !document.querySelector<HTMLVideoElement>("[data-role=clip-compared]")!.seeking);
      const times = await page.evaluate(() => [document.querySelector<HTMLVideoElement>("[data-role=clip]")!.currentTime, document.querySelector<HTMLVideoElement>("[data-role=clip-compared]")!.currentTime]);
      expect(Math.abs(times[0]! + metas[0]!.offset_s - a.peak_time_s) < 0.002, `main clip at its release: ${times[0]} + ${metas[0]!.offset_s} vs ${a.peak_time_s}`);
      expect(Math.abs(times[1]! + metas[1]!.offset_s - b.peak_time_s) < 0.002, `compared clip at its release: ${times[1]} + ${metas[1]!.offset_s} vs ${b.peak_time_s}`);
      // a phone: one column
      await page.setViewportSize({ width: 390, height: 844 });
      const columns = await page.evaluate(() => getComputedStyle(document.querySelector(".throw-with-video")!).gridTemplateColumns.split(" ").length);
      expectEqual(columns, 1, "columns of the video and the path on a phone");
      await screenshot(page, "video-compare-phone");

      expect(errors.length >= 4, `frames measured: ${errors.length} (${skipped} not seen by the observer, ${outside} outside the clip)`);
      const worst = Math.max(...errors.map(Math.abs));
      const sorted = errors.map(Math.abs).sort((x, y) => x - y);
      w.measurements["video sync error max |ms|"] = Number(worst.toFixed(1));
      w.measurements["video sync error median |ms|"] = Number(sorted[Math.floor(sorted.length / 2)]!.toFixed(1));
      w.measurements["video sync frames measured"] = errors.length;
      console.log(`      sync error over ${errors.length} frames (${skipped} not seen by the observer, ${outside} outside the clip): median ${sorted[Math.floor(sorted.length / 2)]!.toFixed(1)} ms, max ${worst.toFixed(1)} ms (target <= ${SYNC_TARGET_MS} ms)`);
      expect(worst <= SYNC_TARGET_MS, `sync error ${worst.toFixed(1)} ms is over the target of ${SYNC_TARGET_MS} ms`);
    }, { allowErrors: (e) => e.includes("ERR_INTERNET_DISCONNECTED") || e.includes("Failed to load resource") }))],

    ["video: another coach or athlete gets 404 for the clip", async () => {
      expect(ids.length > 0, "needs the clips of the first video test");
      w.server.createUser("coach2@e2e.test", "coach2-pass-1", "coach", "Other Coach");
      const other = await Api.login(w.server.base, "coach2@e2e.test", "coach2-pass-1");
      const ben = await Api.login(w.server.base, w.ben.email, w.ben.password);
      const ana = await Api.login(w.server.base, w.ana.email, w.ana.password);
      for (const [who, api] of [["another coach", other], ["another athlete", ben]] as const) {
        const r = await api.request<{ detail: string }>("GET", `/api/throws/${ids[0]}/video`);
        expectEqual([r.status, r.body.detail], [404, "Throw not found"], `${who} asking for the clip`);
      }
      const own = await ana.request<unknown[]>("GET", `/api/throws/${ids[0]}/videos`);
      expectEqual([own.status, own.body.length], [200, 1], "the athlete's own clip");
      const part = await fetch(`${w.server.base}/api/throws/${ids[0]}/video`, { headers: { Authorization: `Bearer ${(ana as unknown as { token: string }).token}`, Range: "bytes=0-99" } });
      expectEqual([part.status, part.headers.get("content-range")?.startsWith("bytes 0-99/")], [206, true], "a range of the athlete's own clip");
    }],

    ["video: the clip goes with its throw; undo keeps it", () => withBrowser("video-delete", async ({ page }) => {
      expect(ids.length > 1, "needs the clips of the first video test");
      const id = ids[1]!;
      const stored = () => (existsSync(join(mediaDir(), id)) ? readdirSync(join(mediaDir(), id)) : []);
      expectEqual(stored().length, 1, "clip files stored for the throw");
      await login(page, w.server.base, w.coach.email, w.coach.password);
      await page.goto(`${w.server.base}/throws/${id}`);
      await page.waitForSelector("[data-role=video-panel] video");
      await page.click("[data-role=delete]");
      await page.click("[data-role=undo]");
      await page.waitForSelector("[data-role=undo-bar][data-state=undone]", { state: "attached" });
      expectEqual((await w.coachApi.request("GET", `/api/throws/${id}/video`)).status, 200, "the clip after an undone delete");
      await page.click("[data-role=delete]");
      await page.waitForSelector("[data-role=undo-bar][data-state=deleted]", { state: "attached", timeout: 20_000 });
      expectEqual((await w.coachApi.request("GET", `/api/throws/${id}/video`)).status, 404, "the clip after its throw was deleted");
      expectEqual(stored(), [], "clip files left for the deleted throw");
    })],

    ["video: camera refused or missing, the throw is still captured and saved", () => withBrowser("video-no-camera", async ({ page }) => {
      // no fake camera here: headless Chromium has no camera at all
      await login(page, w.server.base, w.coach.email, w.coach.password);
      await page.goto(`${w.server.base}/capture`);
      await page.check("[data-role=camera-on]");
      await waitFor("the camera's failure said", async () => (await page.getAttribute("[data-role=camera-status]", "data-state")) === "error", 15_000);
      const text = (await page.textContent("[data-role=camera-status]")) ?? "";
      expect(text.includes("without video"), `the message says throws go on without video: ${text}`);
      expect(!(await page.isChecked("[data-role=camera-on]")), "the switch goes back off");
      await page.click("[data-role=simulate]");
      await page.click("[data-role=start-capture]");
      await transferDone(page);
      const id = await saveThrow(page, w.ana.name, "47.0", "");
      await waitFor("the throw on the server", async () => (await w.coachApi.request("GET", `/api/throws/${id}`)).status === 200, 20_000);
      expectEqual((await w.coachApi.request<unknown[]>("GET", `/api/throws/${id}/videos`)).body, [], "clips of a throw made without camera");
      await page.goto(`${w.server.base}/throws/${id}`);
      await page.waitForSelector("[data-role=chart] .main-svg", { timeout: 20_000 });
      expectEqual(await page.locator("[data-role=video-panel]").count(), 0, "video panels on a throw without video");
    })],
  ];
}

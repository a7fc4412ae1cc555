// The high-g add-on end to end (issue 14): devsim's core with a simulated ADXL375 beside the IMU
// sends a spec_version 2 capture (SPEC 4.5); the page decodes, draws and acknowledges it, the
// server stores and processes it, the throw page shows it.
import { colourfulPixels, login, screenshot } from "./lib/browser";
import { devsim } from "./lib/devsim";
import { expect, expectEqual, waitFor } from "./lib/harness";
import { decodeCaptureLog } from "../../web/src/frame-spec/index";
import { captureWithDevice, checkAck, fakeLog, MIN_PATH_PIXELS, saveThrow, uploadedOnce, withBrowser, type World } from "./specs";

export function highgSpecs(w: World): [string, () => Promise<void>][] {
  const t = (name: string) => `${w.tag} ${name}`;
  return [
    [t("high-g add-on: a dual capture from the device simulator to the server and the throw page"), () => withBrowser(`${w.tag}-highg`, async ({ page }) => {
      const capture = devsim(9, { highg: "adxl375" });
      expectEqual(capture.summary.spec_version, 2, "devsim's capture with the add-on is spec_version 2");
      expect((capture.summary.highg_samples ?? 0) > 0, `devsim kept high-g samples: ${capture.summary.highg_samples}`);
      // What the browser will reassemble: the TypeScript codec reads the add-on's block and frames.
      const decoded = decodeCaptureLog(capture.log);
      expectEqual(decoded.header.spec_version, 2, "decoded header spec_version");
      expectEqual(decoded.header.highg?.part, "ADXL375", "decoded high-g part");
      expectEqual(decoded.highg?.samples.length, capture.summary.highg_samples, "decoded high-g samples");

      await login(page, w.server.base, w.coach.email, w.coach.password);
      await captureWithDevice(page, w, capture);
      checkAck(await fakeLog(page), capture);  // the page's ACK carries the v2 stream's CRC-32
      // Status version 2 from devsim's core: the IMU it was given and the add-on in use.
      expectEqual((await page.textContent("[data-role=status] [data-role=imu]"))?.trim(), "LSM9DS1", "status IMU");
      expectEqual((await page.textContent("[data-role=status] [data-role=highg]"))?.trim(), "high-g: ADXL375", "status add-on");
      expectEqual((await page.textContent("[data-role=status] [data-role=free-heap]"))?.trim(), "free heap not measured", "status heap (devsim has no mbed heap)");
      expect((await colourfulPixels(page)) > MIN_PATH_PIXELS, "the capture page draws the dual capture's path");
      const id = await saveThrow(page, w.ana.name, "47.0", "e2e high-g add-on");
      await page.waitForSelector(`[data-role=local] li[data-id="${id}"][data-status=uploaded]`, { timeout: 20_000 });
      const detail = await uploadedOnce(w, id, w.ana.id);
      expectEqual(detail.crc32, capture.summary.crc32, "stored capture CRC-32 (the v2 stream's, devsim's)");
      expect(detail.peak_speed_mps > 5 && detail.peak_speed_mps < 40, `server peak speed of the dual capture: ${detail.peak_speed_mps}`);

      await page.goto(`${w.server.base}/throws/${id}`);
      await page.waitForSelector("canvas.path-canvas");
      await waitFor("throw page path drawn", async () => (await colourfulPixels(page)) > MIN_PATH_PIXELS);
      expectEqual(Number(await page.getAttribute("[data-role=peak]", "data-value")), detail.peak_speed_mps, "throw page peak speed");
      await screenshot(page, `${w.tag}-highg-throw`);
    })],
  ];
}

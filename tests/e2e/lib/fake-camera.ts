// A fake camera whose frames carry their own number (issue 21's sync measurement): a Y4M file
// Chromium plays as the camera (--use-file-for-fake-video-capture), each frame showing its
// index as 16 black/white blocks (4 x 4, bit k at row k/4, column k%4), big enough to survive
// video compression. The file loops after FRAMES frames; readers unwrap by time.
import { existsSync, mkdirSync, openSync, closeSync, writeSync } from "node:fs";
import { join } from "node:path";
import type { Page } from "playwright-core";
import { ARTIFACTS } from "./browser";

export const CAMERA_W = 320;
export const CAMERA_H = 240;
export const CAMERA_FPS = 30;
export const FRAMES = 600; // 20 s before the counter repeats

export function makeCounterY4m(): string {
  const dir = join(ARTIFACTS, "..", "fake-camera");
  mkdirSync(dir, { recursive: true });
  const path = join(dir, `counter-${CAMERA_W}x${CAMERA_H}-${CAMERA_FPS}-${FRAMES}.y4m`);
  if (existsSync(path)) return path;
  const fd = openSync(path, "w");
  writeSync(fd, `YUV4MPEG2 W${CAMERA_W} H${CAMERA_H} F${CAMERA_FPS}:1 Ip A1:1 C420jpeg\n`);
  const y = Buffer.alloc(CAMERA_W * CAMERA_H);
  const uv = Buffer.alloc((CAMERA_W / 2) * (CAMERA_H / 2) * 2, 128);
  const bw = CAMERA_W / 4, bh = CAMERA_H / 4;
  for (let n = 0; n < FRAMES; n++) {
    for (let by = 0; by < 4; by++) {
      for (let bx = 0; bx < 4; bx++) {
        const bit = (n >> (by * 4 + bx)) & 1;
        for (let yy = by * bh; yy < (by + 1) * bh; yy++) y.fill(bit ? 235 : 16, yy * CAMERA_W + bx * bw, yy * CAMERA_W + (bx + 1) * bw);
      }
    }
    writeSync(fd, "FRAME\n");
    writeSync(fd, y);
    writeSync(fd, uv);
  }
  closeSync(fd);
  return path;
}

export function fakeCameraArgs(file: string): string[] {
  return ["--use-fake-device-for-media-stream", "--use-fake-ui-for-media-stream", `--use-file-for-fake-video-capture=${file}`];
}

/** In-page source of the counter decoder (shared by the observer and the throw-page reader). */
export const DECODE_SOURCE = `
  window.__decodeCounter = (source, w, h) => {
    const c = window.__counterCanvas ??= Object.assign(document.createElement("canvas"), { width: ${CAMERA_W}, height: ${CAMERA_H} });
    const g = c.getContext("2d", { willReadFrequently: true });
    g.drawImage(source, 0, 0, ${CAMERA_W}, ${CAMERA_H});
    const px = g.getImageData(0, 0, ${CAMERA_W}, ${CAMERA_H}).data;
    let n = 0;
    for (let b = 0; b < 16; b++) {
      const x = (b % 4) * ${CAMERA_W / 4} + ${CAMERA_W / 8}, y = Math.floor(b / 4) * ${CAMERA_H / 4} + ${CAMERA_H / 8};
      if (px[(y * ${CAMERA_W} + x) * 4] > 128) n |= 1 << b;
    }
    return n;
  };`;

/**
 * The truth for frame times: a second consumer of the same fake camera, independent of the
 * page's recorder. A <video> playing it reports each presented frame's capture time through
 * requestVideoFrameCallback (metadata.captureTime: Chromium's own conversion of the capture
 * timestamp to performance.now(), not an estimate from arrivals, which is what the recorder
 * uses), and the frame's number is read from its pixels. Kept as wall-clock ms
 * (timeOrigin + captureTime) so it survives navigating to another document.
 */
export async function startObserver(page: Page): Promise<void> {
  await page.evaluate(`(async () => {
    ${DECODE_SOURCE}
    const stream = await navigator.mediaDevices.getUserMedia({ video: true });
    const v = document.createElement("video");
    v.muted = true; v.playsInline = true; v.srcObject = stream;
    v.style.cssText = "position:fixed;left:-9999px;width:${CAMERA_W}px;height:${CAMERA_H}px";
    document.body.append(v);
    await v.play();
    window.__observed = [];
    const cb = (_now, m) => {
      if (m.captureTime !== undefined) window.__observed.push([window.__decodeCounter(v), performance.timeOrigin + m.captureTime]);
      v.requestVideoFrameCallback(cb);
    };
    v.requestVideoFrameCallback(cb);
  })()`);
}

export type Observed = [number, number][]; // [frame number (mod FRAMES), wall ms of its capture]

/** The capture time (wall ms) of frame `n` nearest to `near_ms`, from the observer's record. */
export function truthWall_ms(observed: Observed, n: number, near_ms: number): number | null {
  let best: number | null = null;
  for (const [m, wall] of observed) {
    if (m !== n) continue;
    if (best === null || Math.abs(wall - near_ms) < Math.abs(best - near_ms)) best = wall;
  }
  return best !== null && Math.abs(best - near_ms) < (FRAMES / CAMERA_FPS) * 500 ? best : null;
}

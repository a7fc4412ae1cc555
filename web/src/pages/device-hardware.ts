// What a status version 2 (SPEC §7) says about the device's hardware, as the capture page
// shows it: the IMU found at boot, the high-g add-on when one is in use, and the free heap
// measured after BLE.begin() (small print: it is for whoever debugs the firmware, not the coach).
import { escapeHtml } from "../app/dom";
import type { Status } from "../frame-spec";

const IMU_WORDS: Record<NonNullable<Status["imu"]>, string> = {
  unknown: "not identified",
  LSM9DS1: "LSM9DS1",
  BMI270_BMM150: "BMI270 + BMM150",
};

/** The free heap as a short phrase: 0 is "not measured", 65535 means that or more. */
export function freeHeapWords(bytes: number): string {
  if (bytes === 0) return "free heap not measured";
  if (bytes >= 0xffff) return "free heap ≥ 65535 B at boot";
  return `free heap ${bytes} B at boot`;
}

/** The `<dt>/<dd>` rows for the status list; empty for a version-1 status (an older device). */
export function hardwareRows(status: Status): string {
  if (status.status_version < 2 || status.imu === undefined) return "";
  const highg = status.highg !== undefined && status.highg !== "none"
    ? `<dt>Add-on</dt><dd data-role="highg">high-g: ${escapeHtml(status.highg)}</dd>`
    : "";
  return `
      <dt>IMU</dt><dd data-role="imu">${escapeHtml(IMU_WORDS[status.imu])}</dd>
      ${highg}
      <dt>Memory</dt><dd data-role="free-heap"><small>${freeHeapWords(status.free_heap_bytes ?? 0)}</small></dd>`;
}

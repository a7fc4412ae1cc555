// @vitest-environment happy-dom
// The device panel alone, on the page's own markup: what the coach sees in each connection state.
import { beforeEach, expect, it } from "vitest";
import { DeviceError } from "../../device/device-error";
import { LINUX_FLAG_URL } from "../../device/choose-device";
import type { Status } from "../../frame-spec";
import { TEMPLATE } from "../capture-template";
import { DevicePanel } from "./device-panel";

let root: HTMLElement;
let panel: DevicePanel;
const $ = (role: string) => root.querySelector<HTMLElement>(`[data-role=${role}]`)!;
const shown = (role: string) => !$(role).hidden;
const status = (held: number): Status =>
  ({ status_version: 2, state: held ? "ready" : "idle", battery_pct: 80, firmware: "1.0.0", mtu: 247, captures_held: held, oldest_capture_id: held ? 1 : 0xffff, last_result: "ok", last_peak_speed_cmps: 0xffff, imu: "LSM9DS1", highg: "none", free_heap_bytes: 0 }) as Status;

beforeEach(() => {
  root = document.createElement("div");
  root.innerHTML = TEMPLATE;
  document.body.replaceChildren(root);
  panel = new DevicePanel(root);
});

it("ready: Start capture offered, Connect and Reconnect not", () => {
  panel.showConnection("ready", "MOLADIS-e5f6", "moladis");
  panel.showStatus(status(0), false);
  expect($("device-panel").dataset.connection).toBe("ready");
  expect($("device-panel").dataset.connected).toBe("moladis"); // the CSS hides the connect row
  expect(shown("start-capture")).toBe(true);
  expect(shown("reconnect")).toBe(false);
  expect($("device-line").textContent).toBe("MOLADIS-e5f6: idle — ready to capture");
});

it.each(["reconnecting", "lost"] as const)("%s: no Start capture, a Reconnect button (defect 1)", (state) => {
  panel.showConnection("ready", "MOLADIS-e5f6", "moladis");
  panel.showConnection(state, "MOLADIS-e5f6", "moladis");
  expect(shown("start-capture")).toBe(false);
  expect(shown("reconnect")).toBe(true);
  expect($("device-line").textContent).toContain("MOLADIS-e5f6");
});

it("idle after a failed set-up: no connected mark, no status left over (defect 3)", () => {
  panel.showConnection("connecting", "MOLADIS-e5f6", "moladis");
  panel.showStatus(status(1), false);
  panel.showConnection("idle", null, null);
  expect($("device-panel").dataset.connected).toBeUndefined();
  expect(shown("start-capture")).toBe(false);
  expect($("status").textContent).toBe("");
  expect(($("download") as HTMLButtonElement).disabled).toBe(true);
});

it("Download follows the captures held and any running transfer (defect 7's button)", () => {
  panel.showConnection("ready", "MOLADIS-e5f6", "moladis");
  panel.showStatus(status(1), false);
  expect(($("download") as HTMLButtonElement).disabled).toBe(false);
  panel.showStatus(status(1), true);
  expect(($("download") as HTMLButtonElement).disabled).toBe(true);
  panel.showStatus(status(0), false);
  expect(($("download") as HTMLButtonElement).disabled).toBe(true);
  expect($("held").textContent).toBe("0");
});

it("an error: the coach's words, the technical detail folded under them (defect 4)", () => {
  panel.showError(new DeviceError("unsupported", "finding the status characteristic 4d4f4c41-0004-4a8e-9c1b-2f5d3e7a6b10: No Characteristics matching UUID", { step: "discover" }));
  expect(shown("error")).toBe(true);
  expect($("error-words").textContent).toMatch(/^This wristband's firmware does not offer what this page needs\. Update the wristband/);
  const detail = $("error-detail") as HTMLDetailsElement;
  expect(detail.open).toBe(false);
  expect(detail.textContent).toContain("4d4f4c41-0004");
  panel.showConnection("ready", "MOLADIS-e5f6", "moladis");
  expect(shown("error")).toBe(false); // a connection that came back clears it
});

it("the Linux notice names the flag (defect 9)", () => {
  Object.defineProperty(navigator, "userAgent", { value: "Mozilla/5.0 (X11; Linux x86_64) Chrome/156.0.0.0", configurable: true });
  root.innerHTML = TEMPLATE;
  new DevicePanel(root);
  expect(shown("bt-missing")).toBe(true);
  expect($("bt-text").textContent).toContain(LINUX_FLAG_URL);
  expect(($("connect") as HTMLButtonElement).disabled).toBe(true);
});

// The capture controller alone (no DOM): chooser -> connection -> automatic transfer -> ACK,
// and what it tells the views on the way.
import { readFileSync } from "node:fs";
import { afterEach, expect, it } from "vitest";
import { DeviceError } from "../device/device-error";
import { SimulatedDevice } from "../device/simulated-device";
import { CaptureController, type ControllerEvents } from "./capture-controller";

const DEMO_LOG = new Uint8Array(readFileSync(new URL("../../public/sim/demo-capture.log", import.meta.url)));
const controllers: CaptureController[] = [];
afterEach(() => controllers.splice(0).forEach((c) => c.disconnect()));

function controller(choose: () => Promise<SimulatedDevice>, beforeAck: () => Promise<void> = async () => {}) {
  const c = new CaptureController({ beforeAck, chooseDevice: choose, transfer: { idle_ms: 60 } });
  controllers.push(c);
  const seen: { event: keyof ControllerEvents; value: unknown }[] = [];
  for (const event of ["connection", "line", "transferDone", "error"] as const) c.on(event, (value) => seen.push({ event, value }));
  return { c, seen };
}

it("a device holding a throw: connected, the throw transferred at once, stored before the ACK, the status read after it", async () => {
  const device = new SimulatedDevice(DEMO_LOG, { heldAtStart: 1, perTick: 16, tick_ms: 1 });
  const order: string[] = [];
  const { c, seen } = controller(async () => device, async () => {
    order.push(`stored (acks so far: ${device.commands.filter((x) => x.op === "ack").length})`);
  });
  const done = new Promise<void>((resolve) => c.on("transferDone", () => resolve()));
  await c.connectReal();
  await done;
  expect(order).toEqual(["stored (acks so far: 0)"]);
  const states = seen.filter((s) => s.event === "connection").map((s) => (s.value as { state: string }).state);
  expect(states).toEqual(["connecting", "ready", "transferring", "ready"]);
  expect(c.status?.captures_held).toBe(0);
  expect(device.commands.map((x) => x.op)).toEqual(["set_time", "start_transfer", "ack"]);
  device.dispose();
});

it("a cancelled chooser says so on the device line and leaves nothing connected", async () => {
  const { c, seen } = controller(async () => {
    throw new DeviceError("cancelled", "No device was chosen.", { step: "choose" });
  });
  await expect(c.connectReal()).rejects.toMatchObject({ code: "cancelled" });
  expect(seen.filter((s) => s.event === "line").map((s) => s.value)).toEqual(["Choose the device in the browser's list…", "No device chosen."]);
  expect(c.state).toBe("idle");
});

it("Start capture with no device is refused with a DeviceError, not a TypeError", async () => {
  const { c } = controller(async () => new SimulatedDevice(DEMO_LOG));
  await expect(c.startCapture()).rejects.toMatchObject({ code: "disconnected", step: "command" });
});

it("a set-up that fails leaves the controller idle and the device line without the chooser's words", async () => {
  const device = new SimulatedDevice(DEMO_LOG);
  const gatt = device.gatt;
  const original = gatt.getPrimaryService.bind(gatt);
  let calls = 0;
  // the first lookup (which profile) answers, the set-up's lookup fails
  gatt.getPrimaryService = async (uuid) => (++calls > 1 ? Promise.reject(new DOMException("GATT operation failed for unknown reason.", "NetworkError")) : original(uuid));
  const { c, seen } = controller(async () => device);
  await expect(c.connectReal()).rejects.toMatchObject({ code: "gatt-failed", step: "discover" });
  expect(c.state).toBe("idle");
  expect(gatt.connected).toBe(false);
  expect(seen.filter((s) => s.event === "line").at(-1)?.value).toBe("No device connected.");
  device.dispose();
});

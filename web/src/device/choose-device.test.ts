import { readFileSync } from "node:fs";
import { expect, it } from "vitest";
import { DeviceError } from "./device-error";
import { bluetoothAvailable, detectKind, NO_BLUETOOTH_MESSAGE, requestDevice } from "./choose-device";
import { SimulatedDevice } from "./simulated-device";

const DEMO_LOG = new Uint8Array(readFileSync(new URL("../../public/sim/demo-capture.log", import.meta.url)));

it("without Web Bluetooth, requestDevice fails with the plain message, not a TypeError", async () => {
  expect(bluetoothAvailable()).toBe(false); // Node has no navigator.bluetooth
  const error = await requestDevice().catch((e: unknown) => e);
  expect(error).toBeInstanceOf(DeviceError);
  expect((error as DeviceError).code).toBe("bluetooth-unavailable");
  expect((error as DeviceError).message).toBe(NO_BLUETOOTH_MESSAGE);
});

it("the bundled demo capture drives a device that speaks the MOLADIS profile", async () => {
  const device = new SimulatedDevice(DEMO_LOG);
  expect(await detectKind(device)).toBe("moladis");
  device.dispose();
});

it("a device with neither profile is refused by name", async () => {
  const device = new SimulatedDevice(DEMO_LOG);
  const gatt = device.gatt;
  const stranger = Object.assign(new EventTarget(), {
    id: "x",
    name: "Heart Rate Strap",
    gatt: { ...gatt, connected: true, connect: async () => stranger.gatt, disconnect: () => {}, getPrimaryService: async () => Promise.reject(new DOMException("no", "NotFoundError")) },
  });
  const error = await detectKind(stranger).catch((e: unknown) => e);
  expect((error as DeviceError).code).toBe("not-moladis");
  expect((error as DeviceError).message).toContain("Heart Rate Strap");
  device.dispose();
});

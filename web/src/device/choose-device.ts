// Picking a device: our service first, the thesis device (`Arduino`, legacy service) as the
// second choice in the same chooser; or the simulated device, which needs no Bluetooth.
import { GATT, LEGACY_GATT } from "../frame-spec";
import { DEFAULT_GATT_TIMEOUTS, DeviceError, withTimeout, type GattTimeouts } from "./device-error";
import type { DeviceLike, GattServerLike } from "./gatt-like";

export type DeviceKind = "moladis" | "legacy";

export function bluetoothAvailable(): boolean {
  return typeof navigator !== "undefined" && "bluetooth" in navigator && navigator.bluetooth !== undefined;
}

export const NO_BLUETOOTH_MESSAGE =
  "This browser cannot talk to Bluetooth devices (Web Bluetooth). Use Chrome or Edge on Android, Windows, macOS or ChromeOS, over HTTPS or on localhost (on Linux, Chrome needs a flag turned on first). Safari, Firefox and every browser on iPhone and iPad lack it. The simulated device, your history and the squad pages work here.";

/** Chrome and Chromium on Linux ship Web Bluetooth behind a flag (it needs BlueZ). */
export const LINUX_FLAG_URL = "chrome://flags/#enable-experimental-web-platform-features";
export const LINUX_BLUETOOTH_MESSAGE =
  `On Linux, Chrome and Chromium keep Web Bluetooth behind a flag: open ${LINUX_FLAG_URL}, set "Experimental Web Platform features" to Enabled and relaunch the browser (the computer needs a Bluetooth adapter and BlueZ, and the page must come over HTTPS or on localhost). The simulated device, your history and the squad pages work meanwhile.`;

/** Desktop Linux (not Android, not ChromeOS), where the flag is the answer, not another browser. */
export function isDesktopLinux(userAgent: string): boolean {
  return /Linux|X11/.test(userAgent) && !/Android|CrOS/.test(userAgent);
}

export function noBluetoothMessage(userAgent = typeof navigator === "undefined" ? "" : navigator.userAgent): string {
  return isDesktopLinux(userAgent) ? LINUX_BLUETOOTH_MESSAGE : NO_BLUETOOTH_MESSAGE;
}

export async function requestDevice(): Promise<DeviceLike> {
  if (!bluetoothAvailable()) throw new DeviceError("bluetooth-unavailable", noBluetoothMessage());
  if (navigator.bluetooth.getAvailability && !(await navigator.bluetooth.getAvailability())) {
    throw new DeviceError("bluetooth-unavailable", "Bluetooth is off or this computer has no Bluetooth adapter. Turn Bluetooth on and press Connect device again.", { step: "choose" });
  }
  try {
    return await navigator.bluetooth.requestDevice({
      filters: [{ services: [GATT.service] }, { name: LEGACY_GATT.name }],
      optionalServices: [GATT.service, LEGACY_GATT.service, GATT.deviceInformation, GATT.battery],
    });
  } catch (error) {
    if (error instanceof DOMException && error.name === "NotFoundError") {
      throw new DeviceError("cancelled", "No device was chosen.", { cause: error, step: "choose" });
    }
    throw new DeviceError("gatt-failed", `Bluetooth refused: ${(error as Error).message}`, { cause: error, step: "choose" });
  }
}

/** Which profile the picked device speaks; it stays connected afterwards, or is disconnected
 * when the answer is neither (or never comes: each step has a time limit). */
export async function detectKind(device: DeviceLike, timeouts: GattTimeouts = DEFAULT_GATT_TIMEOUTS): Promise<DeviceKind> {
  const gatt = device.gatt;
  if (!gatt) throw new DeviceError("gatt-failed", "the device has no GATT server", { step: "connect" });
  const name = device.name ?? "the device";
  let server: GattServerLike;
  try {
    server = await withTimeout(gatt.connect(), timeouts.connect_ms, `connecting to ${name}`, "connect");
  } catch (error) {
    gatt.disconnect();
    if (error instanceof DeviceError) throw error;
    throw new DeviceError("gatt-failed", `could not connect to ${name}: ${(error as Error).message}`, { cause: error, step: "connect" });
  }
  const has = async (service: string): Promise<boolean> => {
    try {
      await withTimeout(server.getPrimaryService(service), timeouts.step_ms, `finding the services of ${name}`, "discover");
      return true;
    } catch (error) {
      if (error instanceof DOMException && error.name === "NotFoundError") return false;
      server.disconnect();
      if (error instanceof DeviceError) throw error;
      throw new DeviceError("gatt-failed", `finding the services of ${name}: ${(error as Error).message}`, { cause: error, step: "discover" });
    }
  };
  if (await has(GATT.service)) return "moladis";
  if (await has(LEGACY_GATT.service)) return "legacy";
  server.disconnect();
  throw new DeviceError("not-moladis", `${device.name ?? "That device"} has neither the MOLADIS service nor the thesis device's service.`, { step: "discover" });
}

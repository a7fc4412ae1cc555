// Picking a device: our service first, the thesis device (`Arduino`, legacy service) as the
// second choice in the same chooser; or the simulated device, which needs no Bluetooth.
import { GATT, LEGACY_GATT } from "../frame-spec";
import { DeviceError } from "./device-error";
import type { DeviceLike, GattServerLike } from "./gatt-like";

export type DeviceKind = "moladis" | "legacy";

export function bluetoothAvailable(): boolean {
  return typeof navigator !== "undefined" && "bluetooth" in navigator && navigator.bluetooth !== undefined;
}

export const NO_BLUETOOTH_MESSAGE =
  "This browser cannot talk to Bluetooth devices (Web Bluetooth). Use Chrome or Edge on Android, Windows, macOS, Linux or ChromeOS, over HTTPS or on localhost. Safari, Firefox and every browser on iPhone and iPad lack it. The simulated device, your history and the squad pages work here.";

export async function requestDevice(): Promise<DeviceLike> {
  if (!bluetoothAvailable()) throw new DeviceError("bluetooth-unavailable", NO_BLUETOOTH_MESSAGE);
  if (navigator.bluetooth.getAvailability && !(await navigator.bluetooth.getAvailability())) {
    throw new DeviceError("bluetooth-unavailable", "Bluetooth is off or this computer has no Bluetooth adapter.");
  }
  try {
    return await navigator.bluetooth.requestDevice({
      filters: [{ services: [GATT.service] }, { name: LEGACY_GATT.name }],
      optionalServices: [GATT.service, LEGACY_GATT.service, GATT.deviceInformation, GATT.battery],
    });
  } catch (error) {
    if (error instanceof DOMException && error.name === "NotFoundError") {
      throw new DeviceError("cancelled", "No device was chosen.", { cause: error });
    }
    throw new DeviceError("gatt-failed", `Bluetooth refused: ${(error as Error).message}`, { cause: error });
  }
}

/** Which profile the picked device speaks; it stays connected afterwards. */
export async function detectKind(device: DeviceLike): Promise<DeviceKind> {
  const gatt = device.gatt;
  if (!gatt) throw new DeviceError("gatt-failed", "the device has no GATT server");
  let server: GattServerLike;
  try {
    server = await gatt.connect();
  } catch (error) {
    throw new DeviceError("gatt-failed", `could not connect to ${device.name ?? "the device"}: ${(error as Error).message}`, { cause: error });
  }
  try {
    await server.getPrimaryService(GATT.service);
    return "moladis";
  } catch {
    // not ours; maybe the thesis device
  }
  try {
    await server.getPrimaryService(LEGACY_GATT.service);
    return "legacy";
  } catch (error) {
    server.disconnect();
    throw new DeviceError("not-moladis", `${device.name ?? "That device"} has neither the MOLADIS service nor the thesis device's service.`, { cause: error });
  }
}

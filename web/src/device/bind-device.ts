/**
 * Binding a wristband to the coach's account so its throws are signed (issue 24 row 11,
 * SPEC §13.1): the page draws a 32-byte secret, registers the device if needed, gives the
 * secret to the server (which seals it and answers a key_id), then writes
 * set_secret(key_id, secret) to the device. The server is told first, so the device never
 * signs with a key the server cannot check; if the device write fails the coach binds again
 * (a new key_id; the unused key stays harmless on the server). Web Bluetooth hides the BLE
 * address, so the device id comes from a capture's header (the page offers binding once a
 * throw from this wristband has arrived).
 */

import { api, call } from "../api/client";
import { toHex } from "../frame-spec";
import { generateDeviceSecret } from "../frame-spec/signature";

export interface BindSteps {
  /** The registered device with this BLE id among the coach's, or null. */
  findDevice(bleId: string): Promise<{ id: number } | null>;
  registerDevice(bleId: string, name: string): Promise<{ id: number }>;
  addKey(deviceId: number, secretHex: string): Promise<{ key_id: number }>;
  /** set_secret over the control characteristic. */
  writeSecret(keyId: number, secretHex: string): Promise<void>;
  secret?: () => Uint8Array;
}

export interface Bound {
  deviceId: number;
  keyId: number;
}

export async function bindDevice(bleId: string, name: string, steps: BindSteps): Promise<Bound> {
  if (!/^[0-9a-f]{12}$/.test(bleId) || bleId === "ffffffffffff") {
    throw new Error(`binding needs a wristband's 12-digit device id, got ${JSON.stringify(bleId)} (the simulated device cannot be bound)`);
  }
  const device = (await steps.findDevice(bleId)) ?? (await steps.registerDevice(bleId, name));
  const secretHex = toHex((steps.secret ?? generateDeviceSecret)());
  const { key_id } = await steps.addKey(device.id, secretHex);
  await steps.writeSecret(key_id, secretHex);
  return { deviceId: device.id, keyId: key_id };
}

/** The steps against this server's API; `writeSecret` comes from the live connection. */
export function apiBindSteps(writeSecret: BindSteps["writeSecret"]): BindSteps {
  return {
    async findDevice(bleId) {
      const devices = await call(api.GET("/api/devices"));
      return devices.find((d) => d.ble_id === bleId && d.registered) ?? null;
    },
    registerDevice: (bleId, name) => call(api.POST("/api/devices", { body: { ble_id: bleId, name, firmware: "", sensor_model: "" } })),
    addKey: (deviceId, secretHex) =>
      call(api.POST("/api/devices/{device_id}/keys", { params: { path: { device_id: deviceId } }, body: { secret_hex: secretHex } })),
    writeSecret,
  };
}

// One error type for everything the device layer can fail at, with the original as `cause`.

export type DeviceErrorCode =
  | "bluetooth-unavailable" // no Web Bluetooth in this browser, or Bluetooth is off
  | "cancelled" // the chooser was closed without picking a device
  | "not-moladis" // the picked device has neither our service nor the legacy one
  | "gatt-failed" // a GATT operation failed
  | "disconnected" // the link dropped and reconnecting gave up
  | "timeout" // the device stopped answering
  | "protocol"; // the device sent something the spec does not allow

export class DeviceError extends Error {
  override readonly name = "DeviceError";
  constructor(
    readonly code: DeviceErrorCode,
    message: string,
    options?: { cause?: unknown },
  ) {
    super(message, options);
  }
}

export function describeError(error: unknown): string {
  if (error instanceof Error) return error.message;
  return String(error);
}

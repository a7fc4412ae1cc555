// One error type for everything the device layer can fail at, with the original as `cause`.

export type DeviceErrorCode =
  | "bluetooth-unavailable" // no Web Bluetooth in this browser, or Bluetooth is off
  | "cancelled" // the chooser was closed without picking a device
  | "not-moladis" // the picked device has neither our service nor the legacy one
  | "unsupported" // our service is there but a characteristic this page needs is not (old firmware)
  | "gatt-failed" // a GATT operation failed
  | "disconnected" // the link dropped and reconnecting gave up
  | "timeout" // the device stopped answering
  | "protocol"; // the device sent something the spec does not allow

/** Which part of the connection failed: the coach's words depend on it (coach-words.ts). */
export type DeviceStep = "choose" | "connect" | "discover" | "subscribe" | "read-status" | "set-time" | "command" | "reconnect" | "transfer";

export class DeviceError extends Error {
  override readonly name = "DeviceError";
  readonly step: DeviceStep | null;
  constructor(
    readonly code: DeviceErrorCode,
    message: string,
    options?: { cause?: unknown; step?: DeviceStep },
  ) {
    super(message, options);
    this.step = options?.step ?? null;
  }
}

export function describeError(error: unknown): string {
  if (error instanceof Error) return error.message;
  return String(error);
}

/** Time limits of the GATT steps (ms). Chromium itself has none on connect or discovery. */
export interface GattTimeouts {
  connect_ms: number;
  step_ms: number;
}

export const DEFAULT_GATT_TIMEOUTS: GattTimeouts = { connect_ms: 10_000, step_ms: 5_000 };

/** `promise`, or a DeviceError "timeout" naming `what` once `ms` have passed without an answer. */
export function withTimeout<T>(promise: Promise<T>, ms: number, what: string, step: DeviceStep): Promise<T> {
  let timer: ReturnType<typeof setTimeout> | undefined;
  const timeout = new Promise<never>((_, reject) => {
    timer = setTimeout(() => reject(new DeviceError("timeout", `${what}: no answer after ${ms} ms`, { step })), ms);
  });
  return Promise.race([promise, timeout]).finally(() => clearTimeout(timer));
}

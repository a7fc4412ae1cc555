// The slice of Web Bluetooth this app uses, as structural types. The browser's BluetoothDevice
// satisfies them, and so does the simulated device (simulated-device.ts), which is how the
// "simulated device" choice runs through exactly the same connection and decoding code.

export interface CharacteristicLike extends EventTarget {
  readonly value?: DataView | undefined;
  readValue(): Promise<DataView>;
  startNotifications(): Promise<unknown>;
  writeValueWithResponse(value: BufferSource): Promise<void>;
}

export interface ServiceLike {
  getCharacteristic(characteristic: string | number): Promise<CharacteristicLike>;
}

export interface GattServerLike {
  readonly connected: boolean;
  connect(): Promise<GattServerLike>;
  disconnect(): void;
  getPrimaryService(service: string | number): Promise<ServiceLike>;
}

export interface DeviceLike extends EventTarget {
  readonly id: string;
  readonly name?: string | undefined;
  readonly gatt?: GattServerLike | undefined;
}

export function bytesOf(view: DataView): Uint8Array {
  // Copy: Chrome may reuse the buffer behind a notification's DataView for the next one.
  return new Uint8Array(view.buffer.slice(view.byteOffset, view.byteOffset + view.byteLength));
}

// A remembered wristband that is out of range when the live page opens: instead of asking the
// coach to add it again, the page watches for its advertisements (BluetoothDevice.
// watchAdvertisements: in Chromium behind --enable-experimental-web-platform-features, the flag
// Web Bluetooth needs on Linux anyway) and connects when one is heard. Where the browser cannot
// watch (no such method, or it refuses), the caller falls back to asking the coach.

/** The part of a BluetoothDevice this needs (the unit tests pass their own). */
export interface AdvertisingDevice {
  watchAdvertisements?: (options?: { signal?: AbortSignal }) => Promise<void>;
  addEventListener(type: "advertisementreceived", listener: () => void): void;
  removeEventListener(type: "advertisementreceived", listener: () => void): void;
}

/** Watches `device` until it is heard once, then stops watching and calls `heard`. Resolves
 * with a function that stops the watch early, or null when the browser cannot watch (then
 * `heard` is never called). */
export async function watchUntilHeard(device: AdvertisingDevice, heard: () => void): Promise<(() => void) | null> {
  if (typeof device.watchAdvertisements !== "function") return null;
  const controller = new AbortController();
  let stopped = false;
  const stop = () => {
    if (stopped) return;
    stopped = true;
    device.removeEventListener("advertisementreceived", onAdvertisement);
    controller.abort();
  };
  const onAdvertisement = () => {
    if (stopped) return;
    stop();
    heard();
  };
  device.addEventListener("advertisementreceived", onAdvertisement);
  try {
    await device.watchAdvertisements({ signal: controller.signal });
  } catch {
    stop(); // not allowed here (no permission, flag off): the coach adds it when it is back
    return null;
  }
  return stop;
}

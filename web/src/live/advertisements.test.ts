// Watching a remembered wristband's advertisements until it is heard (or the browser cannot).
import { describe, expect, it } from "vitest";
import { watchUntilHeard, type AdvertisingDevice } from "./advertisements";

class FakeDevice extends EventTarget implements AdvertisingDevice {
  watching = false;
  signals: AbortSignal[] = [];
  refuse = false;
  async watchAdvertisements(options: { signal?: AbortSignal } = {}): Promise<void> {
    if (this.refuse) throw new DOMException("not allowed", "NotAllowedError");
    this.watching = true;
    this.signals.push(options.signal!);
    options.signal?.addEventListener("abort", () => (this.watching = false));
  }
  advertise(): void {
    if (this.watching) this.dispatchEvent(new Event("advertisementreceived"));
  }
}

describe("watchUntilHeard", () => {
  it("calls back once when the wristband is heard, and stops watching", async () => {
    const device = new FakeDevice();
    let heard = 0;
    const stop = await watchUntilHeard(device, () => heard++);
    expect(stop).not.toBeNull();
    expect(device.watching).toBe(true);
    expect(heard).toBe(0);
    device.advertise();
    expect(heard).toBe(1);
    expect(device.watching).toBe(false); // the watch is aborted once heard
    device.dispatchEvent(new Event("advertisementreceived"));
    expect(heard).toBe(1);
  });

  it("stops early when asked (the coach added it meanwhile)", async () => {
    const device = new FakeDevice();
    let heard = 0;
    const stop = await watchUntilHeard(device, () => heard++);
    stop!();
    expect(device.signals[0]!.aborted).toBe(true);
    device.dispatchEvent(new Event("advertisementreceived"));
    expect(heard).toBe(0);
  });

  it("says it cannot watch when the browser has no watchAdvertisements or refuses it", async () => {
    const bare = Object.assign(new EventTarget(), {}) as AdvertisingDevice;
    expect(await watchUntilHeard(bare, () => {})).toBeNull();
    const refusing = new FakeDevice();
    refusing.refuse = true;
    let heard = 0;
    expect(await watchUntilHeard(refusing, () => heard++)).toBeNull();
    refusing.dispatchEvent(new Event("advertisementreceived"));
    expect(heard).toBe(0);
  });
});

// The connection state machine against a hand-made GATT device whose every step can fail,
// answer late or never (the failures issue 19 met through Chromium's own Web Bluetooth).
import { afterEach, describe, expect, it } from "vitest";
import { encodeStatus, GATT, type Status } from "../frame-spec";
import { DeviceConnection, type ConnectionState } from "./connection";
import { DeviceError } from "./device-error";
import type { CharacteristicLike, DeviceLike, GattServerLike, ServiceLike } from "./gatt-like";
import { MoladisLink } from "./moladis-link";

const STATUS: Status = {
  status_version: 2, state: "idle", battery_pct: 80, firmware: "1.0.0", mtu: 247, captures_held: 0, oldest_capture_id: 0xffff,
  last_result: "ok", last_peak_speed_cmps: 0xffff, imu: "LSM9DS1", highg: "none", free_heap_bytes: 0,
} as Status;

interface Faults {
  refuseConnect?: number; // connection attempts refused (counted down)
  silentDiscovery?: boolean;
  missing?: string[];
  refuseStatusRead?: boolean;
  refuseSetTime?: boolean;
}

class FakeChar extends EventTarget implements CharacteristicLike {
  value: DataView | undefined;
  constructor(private readonly read: () => Promise<Uint8Array>, private readonly write: (b: Uint8Array) => Promise<void> = async () => {}) {
    super();
  }
  async readValue(): Promise<DataView> {
    this.value = new DataView((await this.read()).slice().buffer);
    return this.value;
  }
  async startNotifications(): Promise<this> {
    return this;
  }
  async writeValueWithResponse(value: BufferSource): Promise<void> {
    await this.write(new Uint8Array(value as ArrayBuffer));
  }
}

class FakeDevice extends EventTarget implements DeviceLike {
  readonly id = "fake";
  readonly name = "MOLADIS-test";
  connected = false;
  connects = 0;
  disconnects = 0;
  writes: number[] = [];
  readonly gatt: GattServerLike;
  constructor(readonly faults: Faults = {}) {
    super();
    const device = this;
    const chars = new Map<string, FakeChar>([
      [GATT.data, new FakeChar(async () => new Uint8Array(0))],
      [GATT.control, new FakeChar(async () => new Uint8Array(0), async (b) => {
        device.writes.push(b[0]!);
        if (b[0] === 0x05 && device.faults.refuseSetTime) throw new DOMException("GATT operation failed for unknown reason.", "NotSupportedError");
      })],
      [GATT.status, new FakeChar(async () => {
        if (device.faults.refuseStatusRead) throw new DOMException("GATT operation failed for unknown reason.", "NotSupportedError");
        return encodeStatus(STATUS);
      })],
    ]);
    const service: ServiceLike = {
      async getCharacteristic(uuid) {
        const c = chars.get(String(uuid));
        if (!c || device.faults.missing?.includes(String(uuid))) throw new DOMException(`No Characteristics matching UUID ${uuid} found in Service.`, "NotFoundError");
        return c;
      },
    };
    this.gatt = {
      get connected() {
        return device.connected;
      },
      async connect() {
        device.connects++;
        if ((device.faults.refuseConnect ?? 0) > 0) {
          device.faults.refuseConnect!--;
          throw new DOMException("Connection attempt failed.", "NetworkError");
        }
        device.connected = true;
        return device.gatt;
      },
      disconnect() {
        device.disconnects++;
        device.connected = false;
      },
      async getPrimaryService(uuid) {
        if (device.faults.silentDiscovery) return new Promise<ServiceLike>(() => {});
        if (uuid !== GATT.service) throw new DOMException("No Services matching UUID found in Device.", "NotFoundError");
        return service;
      },
    };
  }
  /** The wristband goes out of range. */
  drop(): void {
    this.connected = false;
    this.dispatchEvent(new Event("gattserverdisconnected"));
  }
}

const TIMEOUTS = { connect_ms: 200, step_ms: 100 };
const open: DeviceConnection[] = [];

function connection(device: FakeDevice, delays = [10, 20, 40, 80]) {
  const c = new DeviceConnection(new MoladisLink(device, TIMEOUTS), { reconnectDelays_ms: delays, attemptsBeforeLost: 3 });
  open.push(c);
  const states: ConnectionState[] = [];
  const warnings: string[] = [];
  const errors: DeviceError[] = [];
  c.on("state", (s) => states.push(s));
  c.on("warning", (w) => warnings.push(w));
  c.on("error", (e) => errors.push(e));
  return { c, states, warnings, errors };
}

async function until(what: string, fn: () => boolean, ms = 2000): Promise<void> {
  const end = Date.now() + ms;
  while (!fn()) {
    if (Date.now() > end) throw new Error(`timed out waiting for ${what}`);
    await new Promise((r) => setTimeout(r, 5));
  }
}

afterEach(() => open.splice(0).forEach((c) => c.close()));

describe("DeviceConnection set-up", () => {
  it("connects, reads the status, sends set_time, and is ready", async () => {
    const device = new FakeDevice();
    const { c, states } = connection(device);
    const statuses: Status[] = [];
    c.on("status", (s) => statuses.push(s));
    await c.open();
    expect(states).toEqual(["connecting", "ready"]);
    expect(device.writes).toEqual([0x05]);
    expect(statuses).toHaveLength(1);
  });

  it("a refused set_time is reported and the connection kept (defect 5)", async () => {
    const device = new FakeDevice({ refuseSetTime: true });
    const { c, states, warnings } = connection(device);
    await c.open();
    expect(states.at(-1)).toBe("ready");
    expect(warnings).toHaveLength(1);
    expect(warnings[0]).toMatch(/date and time/);
    expect(device.connected).toBe(true);
  });

  it.each([
    ["a failed status read", { refuseStatusRead: true }, "gatt-failed"],
    ["a missing characteristic", { missing: [GATT.status] }, "unsupported"],
    ["a refused connection", { refuseConnect: 1 }, "gatt-failed"],
  ] as const)("%s closes the link and leaves the connection idle (defects 2, 3)", async (_, faults, code) => {
    const device = new FakeDevice({ ...faults, missing: "missing" in faults ? [...faults.missing] : undefined });
    const { c, states } = connection(device);
    const error = await c.open().catch((e: unknown) => e);
    expect(error).toBeInstanceOf(DeviceError);
    expect((error as DeviceError).code).toBe(code);
    expect(states).toEqual(["connecting", "idle"]);
    expect(device.connected).toBe(false);
    expect(device.disconnects).toBeGreaterThan(0);
  });

  it("a discovery that never answers times out and closes the link (defect 6)", async () => {
    const device = new FakeDevice({ silentDiscovery: true });
    const { c } = connection(device);
    const started = Date.now();
    const error = (await c.open().catch((e: unknown) => e)) as DeviceError;
    expect(error.code).toBe("timeout");
    expect(error.step).toBe("discover");
    expect(error.message).toMatch(/no answer after 100 ms/);
    expect(Date.now() - started).toBeLessThan(1000);
    expect(device.connected).toBe(false);
  });
});

describe("DeviceConnection after a drop", () => {
  it("reconnects by itself while idle and is ready again (defect 1)", async () => {
    const device = new FakeDevice();
    const { c, states } = connection(device);
    await c.open();
    let reconnected = 0;
    c.on("reconnected", () => reconnected++);
    device.drop();
    expect(c.state).toBe("reconnecting");
    await until("ready again", () => c.state === "ready");
    expect(reconnected).toBe(1);
    expect(device.connects).toBe(2);
    expect(states).toEqual(["connecting", "ready", "reconnecting", "ready"]);
  });

  it("backs off, is lost after the set number of attempts, keeps trying, and Reconnect brings it back", async () => {
    const device = new FakeDevice();
    const { c, errors } = connection(device, [10, 30, 60, 1000]);
    await c.open();
    device.faults.refuseConnect = 1000;
    const attempts: number[] = [];
    const connect = device.gatt.connect.bind(device.gatt);
    device.gatt.connect = () => (attempts.push(Date.now()), connect());
    device.drop();
    await until("lost", () => c.state === "lost");
    expect(attempts).toHaveLength(3);
    const gaps = attempts.slice(1).map((t, i) => t - attempts[i]!);
    expect(gaps[1]!).toBeGreaterThan(gaps[0]!); // the waits grow
    expect(errors).toHaveLength(1);
    expect(errors[0]!.step).toBe("reconnect");
    device.faults.refuseConnect = 0;
    c.reconnectNow(); // the coach presses Reconnect: no wait for the 1 s attempt
    await until("ready after Reconnect", () => c.state === "ready", 500);
  });

  it("a drop during a transfer comes back as transferring", async () => {
    const device = new FakeDevice();
    const { c } = connection(device);
    await c.open();
    c.beginTransfer();
    expect(c.state).toBe("transferring");
    device.drop();
    await until("transferring again", () => c.state === "transferring");
    c.endTransfer();
    expect(c.state).toBe("ready");
  });

  it("close() stops the reconnection", async () => {
    const device = new FakeDevice();
    const { c } = connection(device);
    await c.open();
    device.faults.refuseConnect = 1000;
    device.drop();
    c.close();
    const connects = device.connects;
    await new Promise((r) => setTimeout(r, 100));
    expect(device.connects).toBe(connects);
    expect(c.state).toBe("idle");
  });
});

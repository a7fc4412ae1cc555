// The optional `throws` characteristic (SPEC §7.1): a status version 3 wristband's summaries are
// decoded and emitted; one without it (status version 1/2) connects exactly as before.
import { describe, expect, it } from "vitest";
import { encodeStatus, encodeThrowSummary, GATT, type Status, type ThrowSummary } from "../frame-spec";
import type { DeviceError } from "./device-error";
import type { CharacteristicLike, DeviceLike, GattServerLike, ServiceLike } from "./gatt-like";
import { MoladisLink } from "./moladis-link";

const STATUS: Status = {
  status_version: 3, state: "idle", battery_pct: 80, firmware: "1.0.0", mtu: 247, captures_held: 1, oldest_capture_id: 12,
  last_result: "ok", last_peak_speed_cmps: 2150, imu: "LSM9DS1", highg: "none", free_heap_bytes: 0,
  mode: "continuous", vault_capacity: 22, vault_full: false, vault_storage_error: false,
};
const SUMMARY: ThrowSummary = {
  summary_version: 1, throw_id: 12, detected: true, has_interval: true, release_unix_ms: 1_766_000_000_123n,
  peak_speed_cmps: 2150, peak_speed_low_cmps: 2110, peak_speed_high_cmps: 2190, sample_count: 2142,
};

class Char extends EventTarget implements CharacteristicLike {
  value: DataView | undefined;
  subscribed = false;
  constructor(private readonly read: () => Uint8Array = () => new Uint8Array(0)) {
    super();
  }
  async readValue(): Promise<DataView> {
    this.value = new DataView(this.read().slice().buffer);
    return this.value;
  }
  async startNotifications(): Promise<this> {
    this.subscribed = true;
    return this;
  }
  async writeValueWithResponse(): Promise<void> {}
  notify(bytes: Uint8Array): void {
    this.value = new DataView(bytes.slice().buffer);
    this.dispatchEvent(new Event("characteristicvaluechanged"));
  }
}

function device(withThrows: boolean): { device: DeviceLike; throws: Char } {
  const throws = new Char(() => encodeThrowSummary(SUMMARY));
  const chars = new Map<string, Char>([[GATT.data, new Char()], [GATT.control, new Char()], [GATT.status, new Char(() => encodeStatus(STATUS))]]);
  if (withThrows) chars.set(GATT.throws, throws);
  const service: ServiceLike = {
    async getCharacteristic(uuid) {
      const c = chars.get(String(uuid));
      if (!c) throw new DOMException(`No Characteristics matching UUID ${uuid} found in Service.`, "NotFoundError");
      return c;
    },
  };
  let connected = false;
  const gatt: GattServerLike = {
    get connected() {
      return connected;
    },
    async connect() {
      connected = true;
      return gatt;
    },
    disconnect() {
      connected = false;
    },
    async getPrimaryService(uuid) {
      if (uuid !== GATT.service) throw new DOMException("No Services matching UUID found in Device.", "NotFoundError");
      return service;
    },
  };
  return { device: Object.assign(new EventTarget(), { id: "d", name: "MOLADIS-test", gatt }), throws };
}

describe("MoladisLink and the throws characteristic", () => {
  it("subscribes to throw summaries and emits each one decoded; a bad one is an error event", async () => {
    const { device: d, throws } = device(true);
    const link = new MoladisLink(d, { connect_ms: 200, step_ms: 100 });
    const summaries: ThrowSummary[] = [];
    const errors: DeviceError[] = [];
    link.on("summary", (s) => summaries.push(s));
    link.on("error", (e) => errors.push(e));
    await link.connect();
    expect(link.hasThrowSummaries).toBe(true);
    expect(throws.subscribed).toBe(true);
    throws.notify(encodeThrowSummary(SUMMARY));
    expect(summaries).toEqual([SUMMARY]);
    throws.notify(encodeThrowSummary(SUMMARY).subarray(0, 18));
    expect(errors.map((e) => [e.code, e.message])).toEqual([["protocol", "throw summary notification did not decode: bad_length at byte 0: throw summary must be 20 bytes, got 18"]]);
    expect(await link.readStatus()).toMatchObject({ status_version: 3, mode: "continuous", vault_capacity: 22 });
  });

  it("connects to a wristband without it (status version 2 and before): no summaries, no error", async () => {
    const { device: d } = device(false);
    const link = new MoladisLink(d, { connect_ms: 200, step_ms: 100 });
    await link.connect();
    expect(link.hasThrowSummaries).toBe(false);
    expect((await link.readStatus()).captures_held).toBe(1);
  });
});

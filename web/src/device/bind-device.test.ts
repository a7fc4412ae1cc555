import { describe, expect, it } from "vitest";
import { bindDevice, type BindSteps } from "./bind-device";

function fakeSteps(existing: { id: number } | null, failAddKey = false) {
  const calls: string[] = [];
  const seen: { server?: string; device?: string; keyId?: number } = {};
  const steps: BindSteps = {
    findDevice: async (ble) => (calls.push(`find ${ble}`), existing),
    registerDevice: async (ble) => (calls.push(`register ${ble}`), { id: 41 }),
    addKey: async (id, hex) => {
      calls.push(`key ${id}`);
      if (failAddKey) throw new Error("403 Only the device's owner or an admin can change this");
      seen.server = hex;
      return { key_id: 3 };
    },
    writeSecret: async (keyId, hex) => {
      calls.push(`write ${keyId}`);
      seen.device = hex;
      seen.keyId = keyId;
    },
  };
  return { steps, calls, seen };
}

describe("binding a wristband (SPEC §13.1)", () => {
  it("registers a new device, tells the server first, then writes the same secret to the device", async () => {
    const { steps, calls, seen } = fakeSteps(null);
    expect(await bindDevice("c0ffee000001", "wrist", steps)).toEqual({ deviceId: 41, keyId: 3 });
    expect(calls).toEqual(["find c0ffee000001", "register c0ffee000001", "key 41", "write 3"]);
    expect(seen.server).toMatch(/^[0-9a-f]{64}$/);
    expect(seen.device).toBe(seen.server);
  });
  it("reuses a registered device and draws a fresh secret each time", async () => {
    const a = fakeSteps({ id: 7 });
    const b = fakeSteps({ id: 7 });
    await bindDevice("c0ffee000001", "wrist", a.steps);
    await bindDevice("c0ffee000001", "wrist", b.steps);
    expect(a.calls).toEqual(["find c0ffee000001", "key 7", "write 3"]);
    expect(a.seen.server).not.toBe(b.seen.server);
  });
  it("writes nothing to the device when the server refuses the key", async () => {
    const { steps, calls } = fakeSteps({ id: 7 }, true);
    await expect(bindDevice("c0ffee000001", "wrist", steps)).rejects.toThrow(/owner/);
    expect(calls).not.toContain("write 3");
  });
  it("refuses the simulated device and a malformed id", async () => {
    await expect(bindDevice("ffffffffffff", "sim", fakeSteps(null).steps)).rejects.toThrow(/simulated/);
    await expect(bindDevice("C0FFEE", "x", fakeSteps(null).steps)).rejects.toThrow(/12-digit/);
  });
});

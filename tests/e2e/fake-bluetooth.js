// A fake navigator.bluetooth for the browser tests, injected with page.addInitScript.
// It plays a MOLADIS device whose bytes all come from the firmware's device simulator
// (build/firmware/moladis-devsim): `firstPass` is the capture log devsim wrote (what the
// browser would receive, with devsim's --drop/--dup applied), `notifications` is devsim's
// --notifications-out list of every notification by seq, used to answer RESEND byte for byte.
// The fake parses the control commands itself (not with the app's codec) and records them in
// window.__fakeBle for the test to check. Config: window.__FAKE_BLE_CONFIG__ (set before this).
(() => {
  const cfg = window.__FAKE_BLE_CONFIG__;
  if (!cfg) return;
  const SERVICE = "4d4f4c41-0001-4a8e-9c1b-2f5d3e7a6b10";
  const DATA = "4d4f4c41-0002-4a8e-9c1b-2f5d3e7a6b10";
  const CONTROL = "4d4f4c41-0003-4a8e-9c1b-2f5d3e7a6b10";
  const STATUS = "4d4f4c41-0004-4a8e-9c1b-2f5d3e7a6b10";
  const std = (n) => `0000${n.toString(16).padStart(4, "0")}-0000-1000-8000-00805f9b34fb`;
  const norm = (u) => (typeof u === "number" ? std(u) : String(u).toLowerCase());
  const STATES = ["idle", "stabilising", "capturing", "processing", "ready", "transferring", "acknowledged", "error"];
  const hex = (h) => Uint8Array.from(h.match(/../g).map((b) => parseInt(b, 16)));

  const all = cfg.notifications.map(hex); // index = seq
  const firstPass = cfg.firstPass.map(hex);
  const log = { commands: [], sent: [], connects: 0, failedConnects: 0, requestDeviceOptions: null, disconnects: 0, reads: 0 };
  window.__fakeBle = log;

  let connected = false;
  let state = cfg.heldAtStart > 0 ? 4 : 0;
  let held = cfg.heldAtStart || 0;
  let lastResult = 0;
  let failReconnects = cfg.failReconnects || 0;
  let disconnectAfter = cfg.disconnectAfterSeq ?? null;
  let corruptOnce = cfg.corruptOnce ?? null; // the one deliberate change to devsim's bytes
  let queue = [];
  let pump = null;

  class Char extends EventTarget {
    constructor(uuid, read, write) {
      super();
      this.uuid = uuid;
      this._read = read;
      this._write = write;
      this.notifying = false;
      this.value = undefined;
    }
    async readValue() {
      if (!connected) throw new DOMException("GATT Server is disconnected.", "NetworkError");
      log.reads++;
      this.value = new DataView(this._read().buffer.slice(0));
      return this.value;
    }
    async startNotifications() {
      if (!connected) throw new DOMException("GATT Server is disconnected.", "NetworkError");
      this.notifying = true;
      return this;
    }
    async stopNotifications() {
      this.notifying = false;
      return this;
    }
    async writeValueWithResponse(value) {
      if (!connected) throw new DOMException("GATT Server is disconnected.", "NetworkError");
      const bytes = new Uint8Array(value instanceof ArrayBuffer ? value : value.buffer.slice(value.byteOffset, value.byteOffset + value.byteLength));
      if (!this._write) throw new DOMException("Not supported", "NotSupportedError");
      this._write(bytes);
    }
    notify(bytes) {
      if (!this.notifying) return;
      this.value = new DataView(bytes.slice().buffer);
      this.dispatchEvent(new Event("characteristicvaluechanged"));
    }
  }

  // devsim's own status (SPEC 7) supplies the version-2 tail (imu, highg, free_heap_bytes); without
  // it (an older devsim) the fake speaks version 1, which the page must still read.
  const tail = (cfg.statusTailHex ?? "").match(/../g)?.map((h) => parseInt(h, 16)) ?? [];
  const statusBytes = () => {
    const b = new Uint8Array(tail.length === 4 ? 18 : 14);
    const dv = new DataView(b.buffer);
    b[0] = tail.length === 4 ? 2 : 1;
    if (tail.length === 4) b.set(tail, 14);
    b[1] = state;
    b[2] = cfg.battery;
    const [ma, mi, pa] = cfg.firmware.split(".").map(Number);
    b[3] = ma; b[4] = mi; b[5] = pa;
    dv.setUint16(6, cfg.mtu, true);
    b[8] = held;
    dv.setUint16(9, held > 0 ? cfg.captureId : 0xffff, true);
    b[11] = lastResult;
    dv.setUint16(12, held > 0 ? cfg.peakCmps : 0xffff, true);
    return b;
  };

  const data = new Char(DATA, () => new Uint8Array(0));
  const status = new Char(STATUS, statusBytes);
  const setState = (s) => {
    state = STATES.indexOf(s);
    if (connected) status.notify(statusBytes());
  };

  const send = (seqOrBytes) => {
    queue.push(seqOrBytes);
    if (pump) return;
    pump = setInterval(() => {
      for (let k = 0; k < cfg.perTick; k++) {
        const item = queue.shift();
        if (item === undefined) {
          clearInterval(pump);
          pump = null;
          return;
        }
        let bytes = typeof item === "number" ? all[item] : item;
        const seq = bytes[0] | (bytes[1] << 8);
        if (corruptOnce && corruptOnce.seq === seq) {
          bytes = bytes.slice();
          bytes[corruptOnce.byte] ^= 0x40;
          corruptOnce = null;
          log.corrupted = seq;
        }
        log.sent.push(seq);
        data.notify(bytes);
        if (disconnectAfter !== null && seq === disconnectAfter) {
          disconnectAfter = null;
          linkLost();
          return;
        }
      }
    }, cfg.tick_ms);
  };

  const linkLost = () => {
    connected = false;
    log.disconnects++;
    queue = [];
    if (pump) clearInterval(pump);
    pump = null;
    data.notifying = false;
    status.notifying = false;
    if (state === 5) state = 4;
    device.dispatchEvent(new Event("gattserverdisconnected"));
  };

  const onCommand = (b) => {
    const dv = new DataView(b.buffer, b.byteOffset, b.byteLength);
    const op = b[0];
    lastResult = 0;
    if (op === 0x01 && b.length === 1) {
      log.commands.push({ op: "start_capture" });
      setState("stabilising");
      setTimeout(() => setState("capturing"), cfg.phases_ms[0]);
      setTimeout(() => setState("processing"), cfg.phases_ms[0] + cfg.phases_ms[1]);
      setTimeout(() => {
        held = 1;
        setState("ready");
      }, cfg.phases_ms[0] + cfg.phases_ms[1] + cfg.phases_ms[2]);
    } else if (op === 0x02 && b.length === 3) {
      log.commands.push({ op: "start_transfer", capture_id: dv.getUint16(1, true), at_sent: log.sent.length });
      setState("transferring");
      for (const bytes of firstPass) send(bytes);
    } else if (op === 0x03 && b.length === 7) {
      const from = dv.getUint16(3, true);
      const to = dv.getUint16(5, true);
      log.commands.push({ op: "resend", capture_id: dv.getUint16(1, true), from_seq: from, to_seq: to, at_sent: log.sent.length });
      const last = to === 0xffff ? all.length - 1 : Math.min(to, all.length - 1);
      for (let s = from; s <= last; s++) send(s);
    } else if (op === 0x04 && b.length === 7) {
      const crc = dv.getUint32(3, true);
      log.commands.push({ op: "ack", capture_id: dv.getUint16(1, true), crc32: crc, at_sent: log.sent.length });
      if (crc === cfg.crc32) {
        held = 0;
        setState("acknowledged");
        setTimeout(() => setState("idle"), 200);
      } else {
        lastResult = 6;
        setState(STATES[state]);
      }
    } else if (op === 0x05 && b.length === 9) {
      log.commands.push({ op: "set_time", unix_ms: Number(dv.getBigUint64(1, true)) });
    } else if (op === 0x06 && b.length === 1) {
      log.commands.push({ op: "abort" });
      queue = [];
    } else {
      log.commands.push({ op: "invalid", bytes: Array.from(b) });
      lastResult = 2;
    }
  };

  const text = (s) => () => new TextEncoder().encode(s);
  const services = {
    [SERVICE]: { [DATA]: data, [CONTROL]: new Char(CONTROL, () => new Uint8Array(0), onCommand), [STATUS]: status },
    [std(0x180a)]: {
      [std(0x2a29)]: new Char(std(0x2a29), text("MOLADIS")),
      [std(0x2a24)]: new Char(std(0x2a24), text("LSM9DS1")),
      [std(0x2a26)]: new Char(std(0x2a26), text(cfg.firmware)),
    },
    [std(0x180f)]: { [std(0x2a19)]: new Char(std(0x2a19), () => Uint8Array.of(cfg.battery)) },
  };

  const gatt = {
    get connected() {
      return connected;
    },
    async connect() {
      await new Promise((r) => setTimeout(r, 30));
      if (log.disconnects > 0 && failReconnects > 0) {
        failReconnects--;
        log.failedConnects++;
        throw new DOMException("Connection attempt failed.", "NetworkError");
      }
      connected = true;
      log.connects++;
      return gatt;
    },
    disconnect() {
      if (!connected) return;
      connected = false;
      device.dispatchEvent(new Event("gattserverdisconnected"));
    },
    async getPrimaryService(uuid) {
      if (!connected) throw new DOMException("GATT Server is disconnected.", "NetworkError");
      const chars = services[norm(uuid)];
      if (!chars) throw new DOMException(`No Services matching UUID ${norm(uuid)} found in Device.`, "NotFoundError");
      return {
        uuid: norm(uuid),
        async getCharacteristic(c) {
          const found = chars[norm(c)];
          if (!found) throw new DOMException(`No Characteristics matching UUID ${norm(c)} found in Service.`, "NotFoundError");
          return found;
        },
      };
    },
  };

  const device = new EventTarget();
  Object.assign(device, { id: "fake-devsim-1", name: cfg.name, gatt });

  const bluetooth = {
    async getAvailability() {
      return true;
    },
    async requestDevice(options) {
      log.requestDeviceOptions = JSON.parse(JSON.stringify(options));
      const wanted = (options.filters || []).some((f) => (f.services || []).map(norm).includes(SERVICE));
      if (!wanted) throw new DOMException("User cancelled the requestDevice() chooser.", "NotFoundError");
      return device;
    },
  };
  Object.defineProperty(navigator, "bluetooth", { value: bluetooth, configurable: true });
})();

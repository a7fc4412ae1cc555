// A fake navigator.bluetooth for the browser tests, injected with page.addInitScript.
// It plays a MOLADIS device whose bytes all come from the firmware's device simulator
// (build/firmware/moladis-devsim): `firstPass` is the capture log devsim wrote (what the
// browser would receive, with devsim's --drop/--dup applied), `notifications` is devsim's
// --notifications-out list of every notification by seq, used to answer RESEND byte for byte.
// The fake parses the control commands itself (not with the app's codec) and records them in
// window.__fakeBle for the test to check. Its status (version 3, on devsim's own status:
// cfg.statusBase) and its throw summary are written by the firmware's codec
// (window.__moladisDeviceValue, lib/device-values.ts), never by hand. Config:
// window.__FAKE_BLE_CONFIG__ (set before this).
(() => {
  const cfg = window.__FAKE_BLE_CONFIG__;
  if (!cfg) return;
  const SERVICE = "4d4f4c41-0001-4a8e-9c1b-2f5d3e7a6b10";
  const DATA = "4d4f4c41-0002-4a8e-9c1b-2f5d3e7a6b10";
  const CONTROL = "4d4f4c41-0003-4a8e-9c1b-2f5d3e7a6b10";
  const STATUS = "4d4f4c41-0004-4a8e-9c1b-2f5d3e7a6b10";
  const THROWS = "4d4f4c41-0005-4a8e-9c1b-2f5d3e7a6b10";
  const RESULTS = ["ok", "unknown_command", "bad_length", "no_such_capture", "busy", "mtu_changed", "crc_mismatch", "bad_range"];
  const std = (n) => `0000${n.toString(16).padStart(4, "0")}-0000-1000-8000-00805f9b34fb`;
  const norm = (u) => (typeof u === "number" ? std(u) : String(u).toLowerCase());
  const STATES = ["idle", "stabilising", "capturing", "processing", "ready", "transferring", "acknowledged", "error"];
  const hex = (h) => Uint8Array.from(h.match(/../g).map((b) => parseInt(b, 16)));
  if (cfg.devices) {
    installSeveral(cfg); // several wristbands, each with its own devsim captures (the live page)
    return;
  }

  const all = cfg.notifications.map(hex); // index = seq
  const firstPass = cfg.firstPass.map(hex);
  const log = { commands: [], sent: [], connects: 0, failedConnects: 0, requestDeviceOptions: null, disconnects: 0, reads: 0 };
  window.__fakeBle = log;

  let connected = false;
  let state = cfg.heldAtStart > 0 ? 4 : 0;
  let held = cfg.heldAtStart || 0;
  let lastResult = 0;
  let mode = cfg.statusBase.mode ?? "button";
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
      const bytes = await this._read();
      this.value = new DataView(bytes.buffer.slice(0));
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

  // The status as canonical JSON (SPEC 9) on devsim's own (the IMU, add-on, free heap and
  // vault capacity the device core reports); the firmware's codec writes its bytes.
  const statusJson = () => ({
    ...cfg.statusBase, status_version: 3, state: STATES[state], battery_pct: cfg.battery, firmware: cfg.firmware, mtu: cfg.mtu,
    captures_held: held, oldest_capture_id: held > 0 ? cfg.captureId : 0xffff, last_result: RESULTS[lastResult],
    last_peak_speed_cmps: held > 0 ? cfg.peakCmps : 0xffff,
    mode, vault_full: held >= cfg.statusBase.vault_capacity, vault_storage_error: false,
  });
  const encodeStatus = async (json) => hex(await window.__moladisDeviceValue("status", JSON.stringify(json)));
  const statusBytes = () => encodeStatus(statusJson());
  let statusChain = Promise.resolve();

  const data = new Char(DATA, () => new Uint8Array(0));
  const status = new Char(STATUS, statusBytes);
  // SPEC 7.1: a read gives the newest summary told; the device tells them for list_held only in
  // button mode (device.cpp listHeld/sendThrow: detected = false).
  let lastSummary = new Uint8Array(0);
  const throws = new Char(THROWS, () => lastSummary);
  // A status notification of the state now (a snapshot), sent in order once encoded.
  const setState = (s) => {
    state = STATES.indexOf(s);
    if (!connected) return;
    const json = statusJson();
    statusChain = statusChain.then(async () => {
      const bytes = await encodeStatus(json);
      if (connected) status.notify(bytes);
    }).catch((e) => (log.errors = [...(log.errors ?? []), String(e)]));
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
    throws.notifying = false;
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
    } else if (op === 0x11 && b.length === 2) {
      log.commands.push({ op: "set_mode", mode: b[1] });
      if (b[1] > 1) lastResult = 7; // bad_range
      else mode = b[1] === 1 ? "continuous" : "button";
      setState(STATES[state]);
    } else if (op === 0x12 && b.length === 3) {
      const id = dv.getUint16(1, true);
      log.commands.push({ op: "delete_throw", throw_id: id });
      if (held > 0 && id === cfg.captureId) held = 0;
      else lastResult = 3; // no_such_capture
      setState(held > 0 ? STATES[state] : "idle");
    } else if (op === 0x13 && b.length === 1) {
      log.commands.push({ op: "list_held" });
      if (held > 0) {
        setTimeout(() => {
          lastSummary = hex(cfg.summaryHex);
          throws.notify(lastSummary); // after the write's response
        }, 0);
      }
    } else {
      log.commands.push({ op: "invalid", bytes: Array.from(b) });
      // control_command.cpp: an op it knows with the wrong length is bad_length, else unknown_command
      lastResult = [0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x11, 0x12, 0x13].includes(op) ? 2 : 1;
    }
  };

  const text = (s) => () => new TextEncoder().encode(s);
  const services = {
    [SERVICE]: { [DATA]: data, [CONTROL]: new Char(CONTROL, () => new Uint8Array(0), onCommand), [STATUS]: status, [THROWS]: throws },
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
      return primaryService(services, uuid);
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
  /** A service of `services` ({ uuid: { uuid: characteristic } }), as the browser's discovery
   * answers it: NotFoundError for a service or characteristic the device lacks. */
  function primaryService(services, uuid) {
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
  }

  // ---- Several wristbands (the live page, tests/e2e/live-specs.ts) ----
  // cfg.devices: [{ id, name, battery, firmware, mtu, statusBase, statusVersion, mode, capacity,
  // captures: [{ notifications, firstPass, crc32, captureId, peakCmps, summaryHex }],
  // heldAtStart }]. Each wristband holds captures in the order it made them and sends the oldest
  // for START_TRANSFER 0xFFFF (or the one named), answers RESEND from that capture's devsim
  // list, and frees it only on an ACK with its CRC. Its status is written by the firmware's codec
  // (window.__moladisDeviceValue, lib/device-values.ts) from its state as canonical JSON, on
  // devsim's own status (statusBase); statusVersion 3 (the default) adds the mode and the vault
  // and the `throws` characteristic: each throw's summary (summaryHex, written by the firmware
  // codec from devsim's capture values) is notified when the throw is made and for list_held;
  // set_mode and delete_throw are answered. statusVersion 2 is a wristband from before.
  // window.__fakeBleControl lets the test make a wristband throw (its next capture becomes
  // held: the device found a throw by itself), walk out of range and back, and hold a
  // transfer's samples back (holdSamples / releaseSamples) to see the page before they come.
  function installSeveral(cfg) {
    const log = { devices: {}, requestDeviceOptions: null, chosen: [] };
    window.__fakeBle = log;
    const bands = cfg.devices.map((d) => makeBand(d, cfg, log));
    // Chrome remembers which devices the user let this origin use (getDevices after a reload).
    const GRANTED_KEY = "__fakeBleGranted";
    const granted = bands.filter((b) => JSON.parse(localStorage.getItem(GRANTED_KEY) ?? "[]").includes(b.device.id)).map((b) => b.device);
    window.__fakeBleControl = {
      throwNow: (id) => bandById(id).throwNow(),
      outOfRange: (id) => bandById(id).outOfRange(),
      backInRange: (id) => bandById(id).backInRange(),
      outOfRangeAfterSeq: (id, seq) => bandById(id).outOfRangeAfterSeq(seq),
      holdSamples: (id) => bandById(id).holdSamples(),
      releaseSamples: (id) => bandById(id).releaseSamples(),
    };
    const bandById = (id) => {
      const band = bands.find((b) => b.device.id === id);
      if (!band) throw new Error(`no fake wristband ${id}: have ${bands.map((b) => b.device.id).join(", ")}`);
      return band;
    };
    const bluetooth = {
      async getAvailability() {
        return true;
      },
      async getDevices() {
        return granted.slice();
      },
      // The chooser: the user picks the first wristband not picked yet (in cfg.devices order).
      async requestDevice(options) {
        log.requestDeviceOptions = JSON.parse(JSON.stringify(options));
        const wanted = (options.filters || []).some((f) => (f.services || []).map(norm).includes(SERVICE));
        const next = bands.find((b) => !granted.includes(b.device) && b.inRange());
        if (!wanted || !next) throw new DOMException("User cancelled the requestDevice() chooser.", "NotFoundError");
        granted.push(next.device);
        localStorage.setItem(GRANTED_KEY, JSON.stringify(granted.map((g) => g.id)));
        log.chosen.push(next.device.id);
        return next.device;
      },
    };
    Object.defineProperty(navigator, "bluetooth", { value: bluetooth, configurable: true });
  }

  function makeBand(d, cfg, rootLog) {
    const captures = d.captures.map((c) => ({ ...c, all: c.notifications.map(hex), first: c.firstPass.map(hex) }));
    const log = { commands: [], sent: [], connects: 0, failedConnects: 0, disconnects: 0, acked: [], summaries: [], errors: [] };
    rootLog.devices[d.id] = log;
    let connected = false;
    let inRange = true;
    let state = 0;
    let lastResult = 0;
    let made = 0; // captures made so far (the next throw is captures[made])
    const held = [];
    for (let k = 0; k < (d.heldAtStart || 0); k++) held.push(captures[made++]);
    if (held.length) state = 4;
    let sending = null; // the capture being transferred
    let leaveAfterSeq = null;
    let queue = [];
    let pump = null;
    let samplesHeld = false;
    const v3 = d.statusVersion !== 2;
    let mode = d.mode;

    // The status as canonical JSON (SPEC 9); the bytes come from the firmware's codec.
    const statusJson = () => {
      const json = {
        ...d.statusBase, status_version: v3 ? 3 : 2, state: STATES[state], battery_pct: d.battery, firmware: d.firmware, mtu: d.mtu,
        captures_held: held.length, oldest_capture_id: held.length ? held[0].captureId : 0xffff, last_result: RESULTS[lastResult],
        last_peak_speed_cmps: held.length ? held[held.length - 1].peakCmps : 0xffff,
      };
      if (v3) Object.assign(json, { mode, vault_capacity: d.capacity, vault_full: held.length >= d.capacity, vault_storage_error: false });
      return json;
    };
    const encodeStatus = async (json) => hex(await window.__moladisDeviceValue("status", JSON.stringify(json)));
    const statusBytes = () => encodeStatus(statusJson());
    let statusChain = Promise.resolve();
    const chars = {};
    const mk = (uuid, read, write) => {
      const c = new EventTarget();
      Object.assign(c, {
        uuid, notifying: false, value: undefined,
        async readValue() {
          if (!connected) throw new DOMException("GATT Server is disconnected.", "NetworkError");
          const bytes = await read();
          c.value = new DataView(bytes.buffer.slice(0));
          return c.value;
        },
        async startNotifications() {
          if (!connected) throw new DOMException("GATT Server is disconnected.", "NetworkError");
          c.notifying = true;
          return c;
        },
        async writeValueWithResponse(value) {
          if (!connected) throw new DOMException("GATT Server is disconnected.", "NetworkError");
          if (!write) throw new DOMException("Not supported", "NotSupportedError");
          write(new Uint8Array(value instanceof ArrayBuffer ? value : value.buffer.slice(value.byteOffset, value.byteOffset + value.byteLength)));
        },
        notify(bytes) {
          if (!c.notifying) return;
          c.value = new DataView(bytes.slice().buffer);
          c.dispatchEvent(new Event("characteristicvaluechanged"));
        },
      });
      chars[uuid] = c;
      return c;
    };
    const data = mk(DATA, () => new Uint8Array(0));
    const status = mk(STATUS, statusBytes);
    let lastSummary = new Uint8Array(0);
    const throws = mk(THROWS, () => lastSummary); // a read gives the newest (SPEC 7.1)
    const summaryOf = (c) => hex(c.summaryHex[mode === "continuous" ? "continuous" : "button"]);
    const tell = (c) => {
      if (!v3 || !connected) return;
      lastSummary = summaryOf(c);
      log.summaries.push(c.captureId);
      throws.notify(lastSummary);
    };
    // A status notification of the state now (snapshot), sent in order once encoded.
    const notifyStatus = () => {
      const json = statusJson();
      statusChain = statusChain.then(async () => {
        const bytes = await encodeStatus(json);
        if (connected) status.notify(bytes);
      }).catch((e) => log.errors.push(String(e)));
    };
    const setState = (s) => {
      state = STATES.indexOf(s);
      if (connected) notifyStatus();
    };
    const send = (bytes) => {
      queue.push(bytes);
      if (pump) return;
      pump = setInterval(() => {
        if (samplesHeld) return; // the test looks at the page before the samples come
        for (let k = 0; k < cfg.perTick; k++) {
          const item = queue.shift();
          if (item === undefined) {
            clearInterval(pump);
            pump = null;
            return;
          }
          const seq = item[0] | (item[1] << 8);
          log.sent.push(seq);
          data.notify(item);
          if (leaveAfterSeq !== null && seq === leaveAfterSeq) {
            leaveAfterSeq = null; // the athlete walks away in the middle of a transfer
            inRange = false;
            linkLost();
            return;
          }
        }
      }, cfg.tick_ms);
    };
    const onCommand = (b) => {
      const dv = new DataView(b.buffer, b.byteOffset, b.byteLength);
      const op = b[0];
      lastResult = 0;
      if (op === 0x02 && b.length === 3) {
        const id = dv.getUint16(1, true);
        log.commands.push({ op: "start_transfer", capture_id: id });
        sending = id === 0xffff ? held[0] : held.find((c) => c.captureId === id);
        if (!sending) {
          lastResult = 3; // no_such_capture
          setState(STATES[state]);
          return;
        }
        queue = [];
        setState("transferring");
        for (const bytes of sending.first) send(bytes);
      } else if (op === 0x03 && b.length === 7) {
        const id = dv.getUint16(1, true);
        const from = dv.getUint16(3, true);
        const to = dv.getUint16(5, true);
        log.commands.push({ op: "resend", capture_id: id, from_seq: from, to_seq: to });
        const c = held.find((x) => x.captureId === id);
        if (!c) {
          lastResult = 3;
          setState(STATES[state]);
          return;
        }
        sending = c;
        const last = to === 0xffff ? c.all.length - 1 : Math.min(to, c.all.length - 1);
        for (let s = from; s <= last; s++) send(c.all[s]);
      } else if (op === 0x04 && b.length === 7) {
        const id = dv.getUint16(1, true);
        const crc = dv.getUint32(3, true);
        log.commands.push({ op: "ack", capture_id: id, crc32: crc });
        const i = held.findIndex((c) => c.captureId === id && c.crc32 === crc);
        if (i < 0) {
          lastResult = 6; // crc_mismatch: the capture stays
          setState(STATES[state]);
          return;
        }
        held.splice(i, 1);
        log.acked.push(id);
        sending = null;
        setState(held.length ? "ready" : "idle");
      } else if (op === 0x05 && b.length === 9) {
        log.commands.push({ op: "set_time", unix_ms: Number(dv.getBigUint64(1, true)) });
      } else if (op === 0x06 && b.length === 1) {
        log.commands.push({ op: "abort" });
        queue = [];
      } else if (v3 && op === 0x11 && b.length === 2) {
        log.commands.push({ op: "set_mode", mode: b[1] });
        if (b[1] > 1) lastResult = 7; // bad_range
        else mode = b[1] === 1 ? "continuous" : "button";
        setState(STATES[state]);
      } else if (v3 && op === 0x12 && b.length === 3) {
        const id = dv.getUint16(1, true);
        log.commands.push({ op: "delete_throw", throw_id: id });
        const i = held.findIndex((c) => c.captureId === id);
        if (i < 0) lastResult = 3;
        else held.splice(i, 1);
        setState(held.length ? STATES[state] : "idle");
      } else if (v3 && op === 0x13 && b.length === 1) {
        log.commands.push({ op: "list_held" });
        const now = held.slice();
        setTimeout(() => now.forEach(tell), 0); // notified after the write's response, oldest first
      } else {
        log.commands.push({ op: "invalid", bytes: Array.from(b) });
        lastResult = 1;
      }
    };
    const control = mk(CONTROL, () => new Uint8Array(0), onCommand);
    const text = (s) => () => new TextEncoder().encode(s);
    const services = {
      [SERVICE]: v3 ? { [DATA]: data, [CONTROL]: control, [STATUS]: status, [THROWS]: throws } : { [DATA]: data, [CONTROL]: control, [STATUS]: status },
      [std(0x180a)]: { [std(0x2a29)]: mk(std(0x2a29), text("MOLADIS")), [std(0x2a26)]: mk(std(0x2a26), text(d.firmware)) },
      [std(0x180f)]: { [std(0x2a19)]: mk(std(0x2a19), () => Uint8Array.of(d.battery)) },
    };
    const linkLost = () => {
      if (!connected) return;
      connected = false;
      log.disconnects++;
      queue = [];
      if (pump) clearInterval(pump);
      pump = null;
      data.notifying = false;
      status.notifying = false;
      throws.notifying = false;
      if (state === 5) state = held.length ? 4 : 0;
      device.dispatchEvent(new Event("gattserverdisconnected"));
    };
    const gatt = {
      get connected() {
        return connected;
      },
      async connect() {
        await new Promise((r) => setTimeout(r, 30));
        if (!inRange) {
          log.failedConnects++;
          throw new DOMException("Connection attempt failed.", "NetworkError");
        }
        connected = true;
        log.connects++;
        return gatt;
      },
      disconnect() {
        linkLost();
      },
      async getPrimaryService(uuid) {
        if (!connected) throw new DOMException("GATT Server is disconnected.", "NetworkError");
        return primaryService(services, uuid);
      },
    };
    const device = new EventTarget();
    Object.assign(device, { id: d.id, name: d.name, gatt });
    return {
      device,
      inRange: () => inRange,
      throwNow() {
        if (made >= captures.length) throw new Error(`fake wristband ${d.id} has no capture left (made ${made} of ${captures.length})`);
        const c = captures[made++];
        held.push(c);
        tell(c); // the summary first: the samples follow only when the page asks
        if (state !== 5) setState("ready");
        else if (connected) notifyStatus();
      },
      holdSamples() {
        samplesHeld = true;
      },
      releaseSamples() {
        samplesHeld = false;
      },
      outOfRange() {
        inRange = false;
        linkLost();
      },
      outOfRangeAfterSeq(seq) {
        leaveAfterSeq = seq;
      },
      backInRange() {
        inRange = true;
      },
    };
  }
})();

// The wristband's GATT table for the emulated peripheral, built from the spec (SPEC §2's table,
// spec.json's UUIDs), and the same table read from the firmware's ble_link.cpp, so a test can
// fail when the two disagree. Properties are what BluetoothEmulation.addCharacteristic takes.
import { readFileSync } from "node:fs";
import { join } from "node:path";
import { ROOT } from "../lib/server";

export interface CharacteristicProperties {
  read?: boolean;
  write?: boolean;
  writeWithoutResponse?: boolean;
  notify?: boolean;
  indicate?: boolean;
}

export interface GattCharacteristic {
  uuid: string;
  /** What the spec calls it: data, control, status, manufacturer_name... */
  name: string;
  properties: CharacteristicProperties;
}

export interface GattService {
  uuid: string;
  name: string;
  characteristics: GattCharacteristic[];
}

/** Client Characteristic Configuration: ArduinoBLE adds it to every notify/indicate
 * characteristic, and Chromium refuses startNotifications() without it. */
export const CCCD = "00002902-0000-1000-8000-00805f9b34fb";

export function fullUuid(uuid: string): string {
  const u = uuid.trim().toLowerCase().replace(/^0x/, "");
  return /^[0-9a-f]{4}$/.test(u) ? `0000${u}-0000-1000-8000-00805f9b34fb` : u;
}

const SPEC_PATH = join(ROOT, "shared/frame_spec/SPEC.md");
const SPEC_JSON_PATH = join(ROOT, "shared/frame_spec/spec.json");
export const BLE_LINK_PATH = join(ROOT, "firmware/moladis/ble_link.cpp");

function propertiesFromWords(words: string): CharacteristicProperties {
  const w = words.toLowerCase();
  const p: CharacteristicProperties = {};
  if (/\bread\b/.test(w)) p.read = true;
  if (/\bwrite\b/.test(w) && !/without response/.test(w)) p.write = true;
  if (/without response/.test(w)) p.writeWithoutResponse = true;
  if (/\bnotify\b/.test(w)) p.notify = true;
  if (/\bindicate\b/.test(w)) p.indicate = true;
  return p;
}

/** SPEC §2's table: one row per MOLADIS characteristic, the standard services with their
 * characteristics named in the value column ("Manufacturer Name `0x2A29` = ..."). A standard
 * characteristic without its own properties in the text is read-only, as the Bluetooth SIG's
 * Device Information service defines it. */
export function gattTableFromSpec(specText = readFileSync(SPEC_PATH, "utf8"), specJson = JSON.parse(readFileSync(SPEC_JSON_PATH, "utf8"))): GattService[] {
  const section = specText.split(/^## 2\. GATT profile/m)[1]?.split(/^## 3\./m)[0];
  if (!section) throw new Error(`${SPEC_PATH}: expected a "## 2. GATT profile" section, found none`);
  const rows = section
    .split("\n")
    .filter((l) => l.startsWith("|") && !/^\|\s*-/.test(l) && !/^\|\s*what\s*\|/.test(l))
    .map((l) => l.split("|").slice(1, -1).map((c) => c.trim()));
  const gatt = specJson.gatt as Record<string, string>;
  const services: GattService[] = [];
  for (const [what, uuidCell, props, value] of rows) {
    const uuid = fullUuid(uuidCell!.replace(/`/g, ""));
    if (props === "primary") {
      const service: GattService = { uuid, name: what!, characteristics: [] };
      // Standard characteristics named in the value column: Name `0x2A29` (read, notify) ...
      for (const m of (value ?? "").matchAll(/([A-Z][A-Za-z ]+?) `(0x[0-9A-Fa-f]{4})`( \(([^)]*)\))?/g)) {
        service.characteristics.push({ uuid: fullUuid(m[2]!), name: m[1]!.trim().toLowerCase().replace(/ /g, "_"), properties: m[4] ? propertiesFromWords(m[4]) : { read: true } });
      }
      services.push(service);
    } else {
      const name = /`(\w+)` characteristic/.exec(what!)?.[1];
      if (!name) throw new Error(`SPEC §2: expected "\`name\` characteristic" in a non-service row, got "${what}"`);
      const owner = services.find((s) => s.uuid === fullUuid(gatt.service!));
      if (!owner) throw new Error("SPEC §2: a characteristic row came before the MOLADIS service row");
      if (gatt[name] !== undefined && fullUuid(gatt[name]!) !== uuid) throw new Error(`SPEC §2 says ${name} is ${uuid}, spec.json says ${gatt[name]}`);
      owner.characteristics.push({ uuid, name, properties: propertiesFromWords(props!) });
    }
  }
  for (const key of ["service", "device_information", "battery"]) {
    if (!services.some((s) => s.uuid === fullUuid(gatt[key]!))) throw new Error(`SPEC §2 has no row for spec.json's gatt.${key} (${gatt[key]})`);
  }
  return services;
}

/** The table the firmware declares: BLEService / BLECharacteristic globals (and the statics
 * made in begin()) with their ArduinoBLE property flags, joined by addCharacteristic(). */
export function gattTableFromFirmware(source = readFileSync(BLE_LINK_PATH, "utf8")): GattService[] {
  const services = new Map<string, GattService>();
  for (const m of source.matchAll(/BLEService\s+(\w+)\("([^"]+)"\)/g)) services.set(m[1]!, { uuid: fullUuid(m[2]!), name: m[1]!, characteristics: [] });
  const chars = new Map<string, GattCharacteristic>();
  for (const m of source.matchAll(/BLE\w*Characteristic\s+(\w+)\(\s*"([^"]+)"\s*,\s*([^,)]+)/g)) {
    const flags = m[3]!.split("|").map((f) => f.trim());
    const p: CharacteristicProperties = {};
    for (const f of flags) {
      if (f === "BLERead") p.read = true;
      else if (f === "BLEWrite") p.write = true;
      else if (f === "BLEWriteWithoutResponse") p.writeWithoutResponse = true;
      else if (f === "BLENotify") p.notify = true;
      else if (f === "BLEIndicate") p.indicate = true;
      else throw new Error(`${BLE_LINK_PATH}: characteristic ${m[1]}: unexpected property flag ${f}`);
    }
    chars.set(m[1]!, { uuid: fullUuid(m[2]!), name: m[1]!, properties: p });
  }
  // `static BLECharacteristic model(...)` is later stored as `modelNumber = &model`.
  for (const m of source.matchAll(/(\w+)\s*=\s*&(\w+);/g)) {
    const c = chars.get(m[2]!);
    if (c) chars.set(m[1]!, c);
  }
  for (const m of source.matchAll(/(\w+)\.addCharacteristic\(\*?(\w+)\)/g)) {
    const service = services.get(m[1]!);
    const c = chars.get(m[2]!);
    if (!service || !c) throw new Error(`${BLE_LINK_PATH}: ${m[0]} names an unknown service or characteristic`);
    service.characteristics.push(c);
  }
  return [...services.values()];
}

/** Every difference between two tables (service set, characteristic set, properties), in words. */
export function gattDifferences(spec: GattService[], firmware: GattService[]): string[] {
  const out: string[] = [];
  const key = (p: CharacteristicProperties) => (["read", "write", "writeWithoutResponse", "notify", "indicate"] as const).filter((k) => p[k]).join("+") || "none";
  for (const s of spec) {
    const f = firmware.find((x) => x.uuid === s.uuid);
    if (!f) {
      out.push(`service ${s.name} (${s.uuid}): in the spec, not in the firmware`);
      continue;
    }
    for (const c of s.characteristics) {
      const fc = f.characteristics.find((x) => x.uuid === c.uuid);
      if (!fc) out.push(`characteristic ${c.name} (${c.uuid}): in the spec, not in the firmware`);
      else if (key(c.properties) !== key(fc.properties)) out.push(`characteristic ${c.name} (${c.uuid}): spec says ${key(c.properties)}, firmware says ${key(fc.properties)}`);
    }
    for (const fc of f.characteristics) if (!s.characteristics.some((c) => c.uuid === fc.uuid)) out.push(`characteristic ${fc.name} (${fc.uuid}): in the firmware, not in the spec`);
  }
  for (const f of firmware) if (!spec.some((s) => s.uuid === f.uuid)) out.push(`service ${f.name} (${f.uuid}): in the firmware, not in the spec`);
  return out;
}

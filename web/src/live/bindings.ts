// Which athlete each wristband throws for, remembered on this phone per Bluetooth device id
// (Chrome keeps a device's id stable for an origin once the user has chosen it), so the coach
// binds a wristband once and every later session starts bound.

export interface Binding {
  athlete_id: number;
  athlete_name: string;
}

export interface BindingStore {
  get(deviceId: string): Binding | null;
  set(deviceId: string, binding: Binding): void;
  remove(deviceId: string): void;
  /** Every remembered device id (the page offers to reconnect these). */
  deviceIds(): string[];
}

export const BINDINGS_KEY = "moladis.live.bindings";

interface KeyValue {
  getItem(key: string): string | null;
  setItem(key: string, value: string): void;
}

/** Bindings in localStorage (a small map; IndexedDB would add an await to every status). */
export function storedBindings(storage: KeyValue = localStorage, key = BINDINGS_KEY): BindingStore {
  const read = (): Record<string, Binding> => {
    try {
      const parsed: unknown = JSON.parse(storage.getItem(key) ?? "{}");
      return parsed && typeof parsed === "object" ? (parsed as Record<string, Binding>) : {};
    } catch {
      return {}; // a damaged entry forgets the bindings rather than breaking the page
    }
  };
  const write = (all: Record<string, Binding>) => storage.setItem(key, JSON.stringify(all));
  return {
    get: (deviceId) => {
      const b = read()[deviceId];
      return b && Number.isInteger(b.athlete_id) && b.athlete_id > 0 ? b : null;
    },
    set: (deviceId, binding) => write({ ...read(), [deviceId]: { athlete_id: binding.athlete_id, athlete_name: binding.athlete_name } }),
    remove: (deviceId) => {
      const all = read();
      delete all[deviceId];
      write(all);
    },
    deviceIds: () => Object.keys(read()),
  };
}

/** In memory, for tests. */
export function memoryBindings(): BindingStore {
  const map = new Map<string, string>();
  return storedBindings({ getItem: (k) => map.get(k) ?? null, setItem: (k, v) => void map.set(k, v) });
}

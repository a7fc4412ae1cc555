import { describe, expect, it } from "vitest";
import { memoryBindings, storedBindings } from "./bindings";
import { lastSeenWords } from "../pages/live/live-words";

describe("wristband bindings", () => {
  it("remembers each device's athlete, and forgets one on remove", () => {
    const b = memoryBindings();
    b.set("dev-1", { athlete_id: 4, athlete_name: "Ana" });
    b.set("dev-2", { athlete_id: 5, athlete_name: "Ben" });
    expect(b.get("dev-1")).toEqual({ athlete_id: 4, athlete_name: "Ana" });
    expect(b.deviceIds().sort()).toEqual(["dev-1", "dev-2"]);
    b.remove("dev-1");
    expect(b.get("dev-1")).toBeNull();
    expect(b.get("dev-2")?.athlete_id).toBe(5);
  });

  it("reads a damaged or foreign entry as no bindings instead of throwing", () => {
    const map = new Map<string, string>([["k", "{not json"]]);
    const store = { getItem: (k: string) => map.get(k) ?? null, setItem: (k: string, v: string) => void map.set(k, v) };
    expect(storedBindings(store, "k").deviceIds()).toEqual([]);
    map.set("k", JSON.stringify({ "dev-1": { athlete_id: "x", athlete_name: 3 } }));
    expect(storedBindings(store, "k").get("dev-1")).toBeNull();
  });
});

describe("last seen", () => {
  it("says how long ago in a coach's words", () => {
    expect(lastSeenWords(null, 1000)).toBe("–");
    expect(lastSeenWords(1000, 5000)).toBe("just now");
    expect(lastSeenWords(0, 42_000)).toBe("42 s ago");
    expect(lastSeenWords(0, 3 * 60_000)).toBe("3 min ago");
  });
});

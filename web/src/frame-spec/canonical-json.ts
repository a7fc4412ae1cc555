/**
 * Canonical JSON (SPEC §9): byte-equal to Python's
 * `json.dumps(obj, sort_keys=True, separators=(",", ":"))`, which is what the three testees
 * compare. Integers only; bigint prints exact digits (u64 fields exceed 2^53).
 * Also a strict parser that keeps integers beyond 2^53 exact as bigint.
 */

import { FrameError } from "./errors.js";

export type JsonValue =
  | null
  | boolean
  | number
  | bigint
  | string
  | JsonValue[]
  | { [key: string]: JsonValue };

/** Keys sorted by Unicode code point, as Python sorts str; UTF-16 order differs above U+FFFF. */
export function compareCodePoints(a: string, b: string): number {
  const surrogate = /[\ud800-\udfff]/;
  if (!surrogate.test(a) && !surrogate.test(b)) return a < b ? -1 : a > b ? 1 : 0;
  const ca = Array.from(a, (c) => c.codePointAt(0)!);
  const cb = Array.from(b, (c) => c.codePointAt(0)!);
  for (let i = 0; i < Math.min(ca.length, cb.length); i++) {
    if (ca[i] !== cb[i]) return ca[i]! - cb[i]!;
  }
  return ca.length - cb.length;
}

const NAMED_ESCAPES: Record<string, string> = {
  '"': '\\"',
  "\\": "\\\\",
  "\n": "\\n",
  "\r": "\\r",
  "\t": "\\t",
  "\b": "\\b",
  "\f": "\\f",
};

/** Python's ensure_ascii escaping: everything outside ' '..'~' becomes \uXXXX (per UTF-16 unit). */
function quote(s: string): string {
  let out = '"';
  for (let i = 0; i < s.length; i++) {
    const ch = s[i]!;
    const code = s.charCodeAt(i);
    const named = NAMED_ESCAPES[ch];
    if (named !== undefined) out += named;
    else if (code < 0x20 || code > 0x7e) out += "\\u" + code.toString(16).padStart(4, "0");
    else out += ch;
  }
  return out + '"';
}

export function canonicalJson(value: JsonValue): string {
  switch (typeof value) {
    case "boolean":
      return value ? "true" : "false";
    case "bigint":
      return value.toString();
    case "number":
      if (!Number.isSafeInteger(value)) {
        throw new FrameError(
          "value_out_of_range",
          0,
          `canonical JSON holds integers only (use bigint beyond 2^53), got ${value}`,
        );
      }
      return String(value === 0 ? 0 : value);
    case "string":
      return quote(value);
    case "object": {
      if (value === null) return "null";
      if (Array.isArray(value)) return "[" + value.map(canonicalJson).join(",") + "]";
      const keys = Object.keys(value).sort(compareCodePoints);
      return "{" + keys.map((k) => quote(k) + ":" + canonicalJson(value[k]!)).join(",") + "}";
    }
    default:
      throw new FrameError("value_out_of_range", 0, `canonical JSON cannot hold a ${typeof value}`);
  }
}

/**
 * Strict JSON parser (RFC 8259). Integers within ±(2^53-1) become numbers, larger ones
 * bigint, so a canonical session's u64 start_unix_ms survives. Errors are `bad_field`
 * with the character offset.
 */
export function parseJson(text: string): JsonValue {
  let i = 0;
  const fail = (expected: string): never => {
    const got = i < text.length ? JSON.stringify(text[i]) : "end of input";
    throw new FrameError("bad_field", i, `JSON: expected ${expected} at character ${i}, got ${got}`);
  };
  const ws = () => {
    while (i < text.length && " \t\n\r".includes(text[i]!)) i++;
  };
  const literal = (word: string, v: JsonValue): JsonValue => {
    if (text.startsWith(word, i)) {
      i += word.length;
      return v;
    }
    return fail(word);
  };
  const str = (): string => {
    i++; // opening quote
    let out = "";
    for (;;) {
      if (i >= text.length) fail('closing "');
      const ch = text[i]!;
      if (ch === '"') {
        i++;
        return out;
      }
      if (ch === "\\") {
        const e = text[i + 1];
        const simple: Record<string, string> = { '"': '"', "\\": "\\", "/": "/", b: "\b", f: "\f", n: "\n", r: "\r", t: "\t" };
        if (e !== undefined && simple[e] !== undefined) {
          out += simple[e];
          i += 2;
        } else if (e === "u" && /^[0-9a-fA-F]{4}$/.test(text.slice(i + 2, i + 6))) {
          out += String.fromCharCode(parseInt(text.slice(i + 2, i + 6), 16));
          i += 6;
        } else {
          i++;
          fail("a JSON escape");
        }
      } else if (ch.charCodeAt(0) < 0x20) {
        fail("no raw control character in a string");
      } else {
        out += ch;
        i++;
      }
    }
  };
  const num = (): number | bigint => {
    const m = /^-?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?/.exec(text.slice(i, i + 400));
    if (!m) return fail("a number");
    i += m[0].length;
    if (m[2] === undefined && m[3] === undefined) {
      const n = Number(m[0]);
      return Number.isSafeInteger(n) ? n : BigInt(m[0]);
    }
    return Number(m[0]);
  };
  const value = (depth: number): JsonValue => {
    if (depth > 64) fail("nesting no deeper than 64");
    ws();
    const ch = text[i];
    if (ch === "{") {
      i++;
      const obj: { [key: string]: JsonValue } = {};
      ws();
      if (text[i] === "}") {
        i++;
        return obj;
      }
      for (;;) {
        ws();
        if (text[i] !== '"') fail("an object key");
        const key = str();
        ws();
        if (text[i] !== ":") fail('":"');
        i++;
        obj[key] = value(depth + 1);
        ws();
        if (text[i] === ",") i++;
        else if (text[i] === "}") {
          i++;
          return obj;
        } else fail('"," or "}"');
      }
    }
    if (ch === "[") {
      i++;
      const arr: JsonValue[] = [];
      ws();
      if (text[i] === "]") {
        i++;
        return arr;
      }
      for (;;) {
        arr.push(value(depth + 1));
        ws();
        if (text[i] === ",") i++;
        else if (text[i] === "]") {
          i++;
          return arr;
        } else fail('"," or "]"');
      }
    }
    if (ch === '"') return str();
    if (ch === "t") return literal("true", true);
    if (ch === "f") return literal("false", false);
    if (ch === "n") return literal("null", null);
    return num();
  };
  const result = value(0);
  ws();
  if (i !== text.length) fail("end of input");
  return result;
}

import { describe, expect, it } from "vitest";

import { canonicalJson, parseJson } from "./canonical-json.js";

describe("canonicalJson equals Python json.dumps(sort_keys=True, separators=(',', ':'))", () => {
  it("sorts keys by code point and escapes like ensure_ascii", () => {
    const value = {
      b: 1,
      a: [1, -2, { z: true, y: null }],
      "\u00e9": '\u00e9\u007f\n\t"\\/\u0001\u{1F600}',
      "\u{1F600}": 1,
      "\uffff": 2,
    };
    // Printed by Python 3 for the same object.
    expect(canonicalJson(value)).toBe(
      '{"a":[1,-2,{"y":null,"z":true}],"b":1,"\\u00e9":"\\u00e9\\u007f\\n\\t\\"\\\\/\\u0001\\ud83d\\ude00","\\uffff":2,"\\ud83d\\ude00":1}',
    );
  });
  it("prints u64 bigints exactly", () => {
    expect(canonicalJson({ start_unix_ms: 18446744073709551615n })).toBe('{"start_unix_ms":18446744073709551615}');
  });
  it("never prints -0", () => expect(canonicalJson([-0, 0, -5])).toBe("[0,0,-5]"));
  it("refuses floats and unsafe numbers", () => {
    expect(() => canonicalJson(1.5)).toThrowError(expect.objectContaining({ code: "value_out_of_range" }));
    expect(() => canonicalJson(2 ** 53)).toThrowError(expect.objectContaining({ code: "value_out_of_range" }));
  });
});

describe("parseJson", () => {
  it("keeps integers beyond 2^53 exact", () => {
    expect(parseJson('{"a":18446744073709551615,"b":9007199254740991}')).toEqual({
      a: 18446744073709551615n,
      b: 9007199254740991,
    });
  });
  it("round-trips canonical text", () => {
    const text = '{"a":[1,-2,{"y":null,"z":true}],"b":"x\\u00e9\\n","c":18446744073709551615}';
    expect(canonicalJson(parseJson(text))).toBe(text);
  });
  it("rejects malformed JSON with the character offset", () => {
    expect(() => parseJson('{"a":1,}')).toThrowError(expect.objectContaining({ code: "bad_field", offset: 7 }));
    expect(() => parseJson("[1] x")).toThrowError(expect.objectContaining({ code: "bad_field", offset: 4 }));
    expect(() => parseJson("01")).toThrowError(expect.objectContaining({ code: "bad_field" }));
  });
});

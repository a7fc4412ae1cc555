import { expect, it } from "vitest";
import { parseTags } from "./throw-edit";

it("tags are comma separated, trimmed, without blanks or repeats", () => {
  expect(parseTags(" wind, new technique,,wind ,  ")).toEqual(["wind", "new technique"]);
  expect(parseTags("")).toEqual([]);
});

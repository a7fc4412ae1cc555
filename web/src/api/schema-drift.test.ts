// The committed client types must be what the server's OpenAPI generates today.
import { readFileSync } from "node:fs";
import { expect, it } from "vitest";
import { generate, openapiFromPython, SCHEMA_PATH } from "../../scripts/api-types";

it("src/api/schema.d.ts matches the server's OpenAPI document", async () => {
  const generated = await generate(openapiFromPython());
  expect(generated.length).toBeGreaterThan(1000);
  expect(readFileSync(SCHEMA_PATH, "utf8")).toBe(generated);
}, 60_000);

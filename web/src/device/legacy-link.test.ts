import { expect, it } from "vitest";
import { decodeLegacyLog, FrameError } from "../frame-spec";
import { legacyCaptureLog } from "./legacy-link";

const ascii = (s: string) => new TextEncoder().encode(s);

it("builds the legacy capture log the codec decodes, in hundredths", () => {
  const log = legacyCaptureLog([ascii(" 0.00 0.00 0.00 0.00"), ascii(" 1.25-0.50 1.1012.34")]);
  expect(decodeLegacyLog(log).legacy).toEqual([
    [0, 0, 0, 0],
    [125, -50, 110, 1234],
  ]);
});

it("a thesis overflow (-12.34 takes 6 characters) is refused at the field, with its log offset", () => {
  const log = legacyCaptureLog([ascii(" 0.00 0.00 0.00 0.00"), ascii("-12.34 0.00 0.00 0.0")]);
  let error: unknown;
  try {
    decodeLegacyLog(log);
  } catch (e) {
    error = e;
  }
  expect(error).toBeInstanceOf(FrameError);
  expect((error as FrameError).code).toBe("legacy_malformed");
  expect((error as FrameError).offset).toBeGreaterThanOrEqual(24);
});

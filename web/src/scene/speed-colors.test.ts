import { expect, it } from "vitest";
import { speedColor, speedColorCss } from "./speed-colors";

it("maps slow to dark blue and fast to yellow, clamping outside 0..1 and NaN", () => {
  expect(speedColorCss(0)).toBe("rgb(31,41,115)");
  expect(speedColorCss(1)).toBe("rgb(252,230,38)");
  expect(speedColor(-5)).toEqual(speedColor(0));
  expect(speedColor(7)).toEqual(speedColor(1));
  expect(speedColor(Number.NaN)).toEqual(speedColor(0));
});

it("gets lighter as speed rises (readable without colour vision)", () => {
  const lum = (f: number) => {
    const [r, g, b] = speedColor(f);
    return 0.2126 * r + 0.7152 * g + 0.0722 * b;
  };
  for (let f = 0; f < 1; f += 0.05) expect(lum(f + 0.05)).toBeGreaterThan(lum(f));
});

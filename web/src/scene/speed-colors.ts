// Speed → colour, shared by the 3D path, its legend and the chart so they read alike.
// Stops from dark blue (slow) to yellow (fast): readable on a phone in sunlight and by
// colour-blind coaches (monotonic lightness).
const STOPS: readonly (readonly [number, number, number])[] = [
  [0.12, 0.16, 0.45],
  [0.13, 0.44, 0.56],
  [0.15, 0.68, 0.5],
  [0.55, 0.82, 0.25],
  [0.99, 0.9, 0.15],
];

/** RGB in 0..1 for `fraction` in 0..1 (clamped). */
export function speedColor(fraction: number): [number, number, number] {
  const f = Math.min(1, Math.max(0, Number.isFinite(fraction) ? fraction : 0)) * (STOPS.length - 1);
  const i = Math.min(STOPS.length - 2, Math.floor(f));
  const t = f - i;
  const a = STOPS[i]!;
  const b = STOPS[i + 1]!;
  return [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t, a[2] + (b[2] - a[2]) * t];
}

export function speedColorCss(fraction: number): string {
  const [r, g, b] = speedColor(fraction);
  return `rgb(${Math.round(r * 255)},${Math.round(g * 255)},${Math.round(b * 255)})`;
}

/** CSS gradient for the legend bar. */
export function speedGradientCss(): string {
  const parts = STOPS.map((_, i) => `${speedColorCss(i / (STOPS.length - 1))} ${Math.round((i / (STOPS.length - 1)) * 100)}%`);
  return `linear-gradient(to right, ${parts.join(", ")})`;
}

// Release speed against distance (issue 23), per implement: the first thing a throws coach looks
// at. A least-squares line distance = intercept + slope * speed and its spread (the residuals'
// standard deviation, n - 2 degrees of freedom) say how much distance a metre per second is
// worth for this athlete and how far single throws stray from it.
export interface SpeedDistancePair {
  throw_id: string;
  implement_kg: number;
  speed_mps: number;
  distance_m: number;
}

export interface SpeedDistanceFit {
  implement_kg: number;
  n: number;
  /** metres of distance per m/s of release speed; null with fewer than 2 distinct speeds */
  slope_m_per_mps: number | null;
  intercept_m: number | null;
  /** residual standard deviation, m; null with fewer than 3 throws */
  spread_m: number | null;
}

export function pairsOf(throws: readonly { id: string; implement_kg: number; peak_speed_mps: number; measured_distance_m: number | null; simulated?: boolean }[]): SpeedDistancePair[] {
  return throws
    .filter((t) => t.measured_distance_m !== null && t.simulated !== true && Number.isFinite(t.peak_speed_mps))
    .map((t) => ({ throw_id: t.id, implement_kg: t.implement_kg, speed_mps: t.peak_speed_mps, distance_m: t.measured_distance_m! }));
}

export function fitLine(pairs: readonly SpeedDistancePair[]): Omit<SpeedDistanceFit, "implement_kg"> {
  const n = pairs.length;
  if (n < 2) return { n, slope_m_per_mps: null, intercept_m: null, spread_m: null };
  const mx = pairs.reduce((s, p) => s + p.speed_mps, 0) / n;
  const my = pairs.reduce((s, p) => s + p.distance_m, 0) / n;
  let sxx = 0;
  let sxy = 0;
  for (const p of pairs) {
    sxx += (p.speed_mps - mx) ** 2;
    sxy += (p.speed_mps - mx) * (p.distance_m - my);
  }
  if (sxx === 0) return { n, slope_m_per_mps: null, intercept_m: null, spread_m: null };
  const slope = sxy / sxx;
  const intercept = my - slope * mx;
  const sse = pairs.reduce((s, p) => s + (p.distance_m - intercept - slope * p.speed_mps) ** 2, 0);
  return { n, slope_m_per_mps: slope, intercept_m: intercept, spread_m: n >= 3 ? Math.sqrt(sse / (n - 2)) : null };
}

/** One fit per implement mass (to the gram), lightest first. */
export function fitByImplement(pairs: readonly SpeedDistancePair[]): SpeedDistanceFit[] {
  const groups = new Map<number, SpeedDistancePair[]>();
  for (const p of pairs) {
    const kg = Math.round(p.implement_kg * 1000) / 1000;
    groups.set(kg, [...(groups.get(kg) ?? []), p]);
  }
  return [...groups.entries()].sort((a, b) => a[0] - b[0]).map(([implement_kg, g]) => ({ implement_kg, ...fitLine(g) }));
}

/** plotly traces: the throws per implement, and each fit's line with a ±spread band. */
export function speedDistanceTraces(pairs: readonly SpeedDistancePair[], fits: readonly SpeedDistanceFit[], speedFactor: number): Record<string, unknown>[] {
  const traces: Record<string, unknown>[] = [];
  for (const fit of fits) {
    const group = pairs.filter((p) => Math.round(p.implement_kg * 1000) / 1000 === fit.implement_kg);
    traces.push({ type: "scatter", mode: "markers", name: `${fit.implement_kg} kg`, x: group.map((p) => p.speed_mps * speedFactor), y: group.map((p) => p.distance_m), marker: { size: 9 } });
    if (fit.slope_m_per_mps === null || fit.intercept_m === null) continue;
    const speeds = group.map((p) => p.speed_mps);
    const xs = [Math.min(...speeds), Math.max(...speeds)];
    const line = xs.map((x) => fit.intercept_m! + fit.slope_m_per_mps! * x);
    const spread = fit.spread_m ?? 0;
    traces.push({ type: "scatter", mode: "lines", name: `${fit.implement_kg} kg fit ± spread`, x: [...xs, ...[...xs].reverse()].map((x) => x * speedFactor), y: [...line.map((y) => y + spread), ...[...line].reverse().map((y) => y - spread)], fill: "toself", line: { width: 0 }, opacity: 0.25, hoverinfo: "skip", showlegend: false });
    traces.push({ type: "scatter", mode: "lines", name: `${fit.implement_kg} kg fit`, x: xs.map((x) => x * speedFactor), y: line, line: { width: 2 } });
  }
  return traces;
}

// The part of plotly.js this app calls. (plotly.js-cartesian-dist-min ships no types, and the
// community types pull in all of plotly.js's; these four calls are all we need.)
declare module "plotly.js-cartesian-dist-min" {
  export interface PlotlyFigure {
    data: unknown[];
    layout?: Record<string, unknown>;
    config?: Record<string, unknown>;
  }
  export function react(
    root: HTMLElement,
    data: unknown[],
    layout?: Record<string, unknown>,
    config?: Record<string, unknown>,
  ): Promise<HTMLElement>;
  export function purge(root: HTMLElement): void;
  export const Plots: { resize(root: HTMLElement): void };
  const Plotly: { react: typeof react; purge: typeof purge; Plots: typeof Plots };
  export default Plotly;
}

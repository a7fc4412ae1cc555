"""Release speed against distance per athlete and implement (issue 23): the least-squares line
distance = intercept + slope * speed and its spread, the residuals' standard deviation with
n - 2 degrees of freedom. The same definition as the web's charts/speed-distance.ts, so the CSV's
fit columns and the history and squad pages agree: simulated throws and throws without a
distance are left out, implements are told apart to the gram."""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

from moladis.app.models import Throw

FIT_COLUMNS = ("fit_n", "fit_slope_m_per_mps", "fit_intercept_m", "fit_spread_m", "fit_residual_m")


@dataclass(frozen=True)
class SpeedDistanceFit:
    n: int
    slope_m_per_mps: float | None  # None with fewer than 2 distinct speeds
    intercept_m: float | None
    spread_m: float | None  # None with fewer than 3 throws


def fit_line(pairs: list[tuple[float, float]]) -> SpeedDistanceFit:
    """`pairs`: (release speed m/s, distance m)."""
    n = len(pairs)
    if n < 2:
        return SpeedDistanceFit(n, None, None, None)
    mx = sum(x for x, _ in pairs) / n
    my = sum(y for _, y in pairs) / n
    sxx = sum((x - mx) ** 2 for x, _ in pairs)
    if sxx == 0:
        return SpeedDistanceFit(n, None, None, None)
    slope = sum((x - mx) * (y - my) for x, y in pairs) / sxx
    intercept = my - slope * mx
    sse = sum((y - intercept - slope * x) ** 2 for x, y in pairs)
    return SpeedDistanceFit(n, slope, intercept, math.sqrt(sse / (n - 2)) if n >= 3 else None)


def _group(t: Throw) -> tuple[int, float]:
    return t.athlete_id, round(t.implement_kg, 3)


def fits_by_athlete_implement(throws: Iterable[Throw]) -> dict[tuple[int, float], SpeedDistanceFit]:
    pairs: dict[tuple[int, float], list[tuple[float, float]]] = {}
    for t in throws:
        pairs.setdefault(_group(t), [])
        if t.measured_distance_m is not None and not t.simulated and math.isfinite(t.peak_speed_mps):
            pairs[_group(t)].append((t.peak_speed_mps, t.measured_distance_m))
    return {key: fit_line(p) for key, p in pairs.items()}


def fit_cells(t: Throw, fits: dict[tuple[int, float], SpeedDistanceFit]) -> list[float | int | None]:
    """The fit of the throw's athlete and implement, and how far this throw lies from its line
    (distance minus the line's distance at its speed; none without a distance or a line)."""
    fit = fits.get(_group(t)) or SpeedDistanceFit(0, None, None, None)
    residual = None
    if fit.slope_m_per_mps is not None and fit.intercept_m is not None and t.measured_distance_m is not None and not t.simulated:
        residual = t.measured_distance_m - (fit.intercept_m + fit.slope_m_per_mps * t.peak_speed_mps)
    return [fit.n, fit.slope_m_per_mps, fit.intercept_m, fit.spread_m, residual]

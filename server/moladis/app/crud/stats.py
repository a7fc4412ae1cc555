"""Trends per athlete and squad comparison, computed with numpy over narrow rows.

The queries read four columns of `throws` through the (athlete_id, captured_at) index; the
statistics are a few vectorised passes, so an athlete with 1,000 throws or a squad with 10,000
answers in milliseconds.
"""

from __future__ import annotations

import datetime as dt
import uuid
from collections import defaultdict

import numpy as np
from sqlalchemy import select
from sqlalchemy.orm import Session

from moladis.app import schemas
from moladis.app.crud.throws import apply_filters
from moladis.app.models import Athlete, Throw

SECONDS_PER_DAY = 86400.0


def _points(db: Session, stmt) -> list[tuple]:  # noqa: ANN001
    return list(db.execute(stmt).all())


def athlete_trends(
    db: Session,
    *,
    athlete: Athlete,
    rolling_n: int,
    date_from: dt.date | None = None,
    date_to: dt.date | None = None,
    implement_kg: float | None = None,
) -> schemas.AthleteTrends:
    stmt = select(Throw.id, Throw.captured_at, Throw.implement_kg, Throw.peak_speed_mps).where(
        Throw.athlete_id == athlete.id
    )
    stmt = apply_filters(stmt, date_from=date_from, date_to=date_to, implement_kg=implement_kg)
    rows = _points(db, stmt.order_by(Throw.captured_at, Throw.id))
    per_throw = [
        schemas.ThrowPoint(throw_id=i, captured_at=t, implement_kg=kg, peak_speed_mps=v) for i, t, kg, v in rows
    ]
    speeds = np.array([r[3] for r in rows], dtype=float)

    by_day: dict[dt.date, list[float]] = defaultdict(list)
    by_kg: dict[float, list[float]] = defaultdict(list)
    for _, t, kg, v in rows:
        by_day[t.date()].append(v)
        by_kg[round(kg, 3)].append(v)
    per_day = [
        schemas.DayPoint(
            date=d, count=len(v), best_peak_speed_mps=max(v), mean_peak_speed_mps=float(np.mean(v))
        )
        for d, v in sorted(by_day.items())
    ]
    by_implement = [
        schemas.ImplementStats(
            implement_kg=kg, count=len(v), best_peak_speed_mps=max(v), mean_peak_speed_mps=float(np.mean(v))
        )
        for kg, v in sorted(by_kg.items())
    ]
    rolling = rolling_max(speeds, rolling_n)
    rolling_best = [
        schemas.RollingPoint(throw_id=r[0], captured_at=r[1], rolling_best_mps=float(b))
        for r, b in zip(rows, rolling, strict=True)
    ]
    best = per_throw[int(np.argmax(speeds))] if len(rows) else None
    return schemas.AthleteTrends(
        athlete_id=athlete.id,
        count=len(rows),
        rolling_n=rolling_n,
        personal_best=best,
        per_throw=per_throw,
        per_day=per_day,
        rolling_best=rolling_best,
        by_implement=by_implement,
    )


def rolling_max(values: np.ndarray, n: int) -> np.ndarray:
    """Best of the last `n` values at each position (fewer at the start)."""
    if len(values) == 0:
        return values
    padded = np.concatenate([np.full(n - 1, -np.inf), values])
    windows = np.lib.stride_tricks.sliding_window_view(padded, n)
    return windows.max(axis=1)


def trend_slope_per_day(time_s: np.ndarray, values: np.ndarray) -> float | None:
    """Least-squares slope of value over time, per day; None with fewer than two distinct days."""
    if len(values) < 2:
        return None
    days = (time_s - time_s.min()) / SECONDS_PER_DAY
    if np.ptp(np.floor(days)) < 1:
        return None
    dx = days - days.mean()
    return float(np.dot(dx, values - values.mean()) / np.dot(dx, dx))


def squad_comparison(
    db: Session,
    *,
    squad_id: int,
    date_from: dt.date | None = None,
    date_to: dt.date | None = None,
    implement_kg: float | None = None,
) -> schemas.SquadComparison:
    athletes = list(db.execute(select(Athlete.id, Athlete.name).where(Athlete.squad_id == squad_id)).all())
    stmt = select(Throw.athlete_id, Throw.captured_at, Throw.peak_speed_mps, Throw.id).join(
        Athlete, Athlete.id == Throw.athlete_id
    ).where(Athlete.squad_id == squad_id)
    stmt = apply_filters(stmt, date_from=date_from, date_to=date_to, implement_kg=implement_kg)
    rows = _points(db, stmt)
    ids = np.array([r[0] for r in rows], dtype=np.int64)
    time_s = np.array([r[1].timestamp() for r in rows], dtype=float)
    speed = np.array([r[2] for r in rows], dtype=float)
    throw_ids = [r[3] for r in rows]

    out: list[schemas.AthleteDistribution] = []
    leaders: list[tuple[float, int, str, uuid.UUID]] = []
    for athlete_id, name in sorted(athletes):
        sel = np.flatnonzero(ids == athlete_id)
        if len(sel) == 0:
            out.append(schemas.AthleteDistribution(
                athlete_id=athlete_id, name=name, count=0, best_peak_speed_mps=None,
                mean_peak_speed_mps=None, min_peak_speed_mps=None, p25_peak_speed_mps=None,
                median_peak_speed_mps=None, p75_peak_speed_mps=None, max_peak_speed_mps=None,
                trend_slope_mps_per_day=None,
            ))
            continue
        v = speed[sel]
        lo, q1, med, q3, hi = np.quantile(v, [0.0, 0.25, 0.5, 0.75, 1.0])
        out.append(schemas.AthleteDistribution(
            athlete_id=athlete_id, name=name, count=len(v), best_peak_speed_mps=float(hi),
            mean_peak_speed_mps=float(v.mean()), min_peak_speed_mps=float(lo),
            p25_peak_speed_mps=float(q1), median_peak_speed_mps=float(med),
            p75_peak_speed_mps=float(q3), max_peak_speed_mps=float(hi),
            trend_slope_mps_per_day=trend_slope_per_day(time_s[sel], v),
        ))
        best = int(sel[int(np.argmax(v))])
        leaders.append((float(hi), athlete_id, name, throw_ids[best]))
    leaders.sort(key=lambda e: (-e[0], e[1]))
    board = [
        schemas.LeaderboardEntry(rank=i + 1, athlete_id=a, name=n, best_peak_speed_mps=b, best_throw_id=t)
        for i, (b, a, n, t) in enumerate(leaders)
    ]
    return schemas.SquadComparison(squad_id=squad_id, athletes=out, leaderboard=board)

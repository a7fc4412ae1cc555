"""Trends per athlete and squad comparison, computed with numpy over narrow rows.

Speed matters here (a coach's dashboard opens several of these at once), so the queries read
plain numbers through Core (no ORM objects, no datetime parsing: `captured_unix_ms`), the
statistics are vectorised, and the results are plain dicts that the routes serialise once.
The shapes are `schemas.AthleteTrends` and `schemas.SquadComparison` (tests validate them).
"""

from __future__ import annotations

import datetime as dt
import uuid
from collections import defaultdict

import numpy as np
from sqlalchemy import String, Text, and_, cast, func, or_, select
from sqlalchemy.orm import Session

from moladis.app.crud.bounds import MAX_SPEED_MPS
from moladis.app.crud.throws import apply_filters
from moladis.app.models import Athlete, Throw

MS_PER_DAY = 86_400_000.0
# Uploads are bounds-checked (crud/bounds.py), but rows stored before that, or written by other
# means, may hold NaN, infinities or absurd values: the statistics leave them out instead of
# failing (PostgreSQL orders NaN above every number, so BETWEEN excludes it too).
# issue 23 (i23): simulated throws (the web app's simulated device) never enter a statistic.
PLAUSIBLE = and_(Throw.peak_speed_mps.between(0.0, MAX_SPEED_MPS), Throw.simulated.is_(False))


def iso_utc(ms: int) -> str:
    """The same text pydantic writes for an aware UTC datetime."""
    return dt.datetime.fromtimestamp(ms / 1000.0, dt.UTC).isoformat().replace("+00:00", "Z")


def uuid_text(value: object) -> str:
    """Throw ids as canonical UUID text (PostgreSQL answers uuid, SQLite 32 hex digits)."""
    if isinstance(value, uuid.UUID):
        return str(value)
    text = str(value)
    if len(text) == 32:
        return f"{text[:8]}-{text[8:12]}-{text[12:16]}-{text[16:20]}-{text[20:]}"
    return text


def rolling_max(values: np.ndarray, n: int) -> np.ndarray:
    """Best of the last `n` values at each position (fewer at the start)."""
    if len(values) == 0:
        return values
    padded = np.concatenate([np.full(n - 1, -np.inf), values])
    return np.lib.stride_tricks.sliding_window_view(padded, n).max(axis=1)


def trend_slope_per_day(time_ms: np.ndarray, values: np.ndarray) -> float | None:
    """Least-squares slope of value over time, per day; None without two distinct days."""
    if len(values) < 2:
        return None
    days = (time_ms - time_ms.min()) / MS_PER_DAY
    if np.ptp(np.floor(days)) < 1:
        return None
    dx = days - days.mean()
    return float(np.dot(dx, values - values.mean()) / np.dot(dx, dx))


def _mean(values: list[float]) -> float:
    return float(sum(values) / len(values))


def athlete_trends(
    db: Session,
    *,
    athlete: Athlete,
    rolling_n: int,
    date_from: dt.date | None = None,
    date_to: dt.date | None = None,
    implement_kg: float | None = None,
    measured_only: bool = False,
) -> dict:
    stmt = select(cast(Throw.id, String), Throw.captured_unix_ms, Throw.implement_kg, Throw.peak_speed_mps,
                  *INTERVAL_COLUMNS).where(Throw.athlete_id == athlete.id, PLAUSIBLE)
    stmt = apply_filters(stmt, date_from=date_from, date_to=date_to, implement_kg=implement_kg,
                         measured_only=measured_only)
    rows = db.connection().execute(stmt.order_by(Throw.captured_unix_ms, Throw.id)).all()
    ids = [uuid_text(r[0]) for r in rows]
    times = [iso_utc(r[1]) for r in rows]
    speeds = np.array([r[3] for r in rows], dtype=float)
    per_throw = [
        {"throw_id": i, "captured_at": t, "implement_kg": r[2], "peak_speed_mps": r[3], **_interval(r[4:])}
        for i, t, r in zip(ids, times, rows, strict=True)
    ]
    by_day: dict[str, list[float]] = defaultdict(list)
    by_kg: dict[float, list[float]] = defaultdict(list)
    for t, r in zip(times, rows, strict=True):
        by_day[t[:10]].append(r[3])
        by_kg[round(r[2], 3)].append(r[3])
    rolling = rolling_max(speeds, rolling_n).tolist()
    return {
        "athlete_id": athlete.id,
        "count": len(rows),
        "rolling_n": rolling_n,
        "personal_best": per_throw[int(np.argmax(speeds))] if rows else None,
        "per_throw": per_throw,
        "per_day": [
            {"date": d, "count": len(v), "best_peak_speed_mps": max(v), "mean_peak_speed_mps": _mean(v)}
            for d, v in sorted(by_day.items())
        ],
        "rolling_best_mps": rolling,
        "by_implement": [
            {"implement_kg": kg, "count": len(v), "best_peak_speed_mps": max(v), "mean_peak_speed_mps": _mean(v)}
            for kg, v in sorted(by_kg.items())
        ],
    }


def _empty_distribution(athlete_id: int, name: str) -> dict:
    keys = ("best", "mean", "min", "p25", "median", "p75", "max")
    out = {"athlete_id": athlete_id, "name": name, "count": 0, "trend_slope_mps_per_day": None}
    out.update({f"{k}_peak_speed_mps": None for k in keys})
    return out


def squad_comparison(
    db: Session,
    *,
    squad_id: int,
    date_from: dt.date | None = None,
    date_to: dt.date | None = None,
    implement_kg: float | None = None,
    measured_only: bool = False,
) -> dict:
    conn = db.connection()
    athletes = conn.execute(select(Athlete.id, Athlete.name).where(Athlete.squad_id == squad_id).order_by(Athlete.id)).all()
    groups = _series_by_athlete(db, squad_id, date_from=date_from, date_to=date_to, implement_kg=implement_kg,
                                measured_only=measured_only)
    out, leaders = [], []
    for athlete_id, name in athletes:
        group = groups.get(athlete_id)
        if group is None:
            out.append(_empty_distribution(athlete_id, name))
            continue
        time_ms, v = group
        lo, q1, med, q3, hi = np.quantile(v, [0.0, 0.25, 0.5, 0.75, 1.0]).tolist()
        out.append({
            "athlete_id": athlete_id, "name": name, "count": len(v), "best_peak_speed_mps": hi,
            "mean_peak_speed_mps": float(v.mean()), "min_peak_speed_mps": lo, "p25_peak_speed_mps": q1,
            "median_peak_speed_mps": med, "p75_peak_speed_mps": q3, "max_peak_speed_mps": hi,
            "trend_slope_mps_per_day": trend_slope_per_day(time_ms, v),
        })
        leaders.append((hi, athlete_id, name))
    best_ids = _best_throw_ids(db, leaders, measured_only)
    leaders.sort(key=lambda e: (-e[0], e[1]))
    board = [
        {"rank": i + 1, "athlete_id": a, "name": n, "best_peak_speed_mps": b, "best_throw_id": best_ids[a][0],
         **best_ids[a][1]}
        for i, (b, a, n) in enumerate(leaders)
    ]
    return {"squad_id": squad_id, "athletes": out, "leaderboard": board}


def _series_by_athlete(
    db: Session, squad_id: int, *, date_from: dt.date | None, date_to: dt.date | None, implement_kg: float | None,
    measured_only: bool = False,
) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """Each athlete's (captured_unix_ms, peak_speed_mps) arrays.

    The database joins each athlete's values into one text per column, so Python parses 2
    strings per athlete in C instead of building 10,000 row objects (3x faster on SQLite and
    PostgreSQL; bench/server.md). Floats travel as round-trip-exact text (17 significant digits),
    so the leaderboard can look the best throw up by its exact value.
    """
    # Both databases feed each row of a group to every aggregate of the query in turn, so the
    # two texts list the same rows in the same order (no ORDER BY needed: the statistics do not
    # depend on it, and sorting is the slow part).
    conn = db.connection()
    if conn.dialect.name == "postgresql":
        times = func.string_agg(cast(Throw.captured_unix_ms, Text), ",")
        speeds = func.string_agg(cast(Throw.peak_speed_mps, Text), ",")  # shortest exact text (PG >= 12)
    else:
        times = func.group_concat(Throw.captured_unix_ms, ",")
        speeds = func.group_concat(func.printf("%!.17g", Throw.peak_speed_mps), ",")  # "!": all 17 digits
    stmt = select(Throw.athlete_id, times, speeds).where(
        Throw.athlete_id.in_(select(Athlete.id).where(Athlete.squad_id == squad_id)), PLAUSIBLE
    )
    stmt = apply_filters(stmt, date_from=date_from, date_to=date_to, implement_kg=implement_kg,
                         measured_only=measured_only)
    return {
        athlete_id: (np.fromstring(t, sep=","), np.fromstring(v, sep=","))
        for athlete_id, t, v in conn.execute(stmt.group_by(Throw.athlete_id)).all()
    }


def _best_throw_ids(db: Session, leaders: list[tuple[float, int, str]],
                    measured_only: bool = False) -> dict[int, tuple[str, dict]]:
    """The throw holding each athlete's best, with its interval (one query; the earliest on a tie)."""
    if not leaders:
        return {}
    match = or_(*(and_(Throw.athlete_id == a, Throw.peak_speed_mps == best) for best, a, _ in leaders))
    stmt = select(Throw.athlete_id, cast(Throw.id, String), *INTERVAL_COLUMNS).where(match).order_by(
        Throw.captured_unix_ms.desc(), Throw.id.desc()
    )
    if measured_only:  # the same best value may also belong to a reconstructed throw
        stmt = stmt.where(Throw.peak_speed_reconstructed.is_(False))
    return {r[0]: (uuid_text(r[1]), _interval(r[2:])) for r in db.connection().execute(stmt).all()}


# Every row that shows a peak speed also says where the true peak may lie, and whether it was
# reconstructed from a clipped accelerometer (NULL on rows not yet reprocessed by moladis-1.5).
INTERVAL_COLUMNS = (Throw.peak_speed_low_mps, Throw.peak_speed_high_mps, Throw.peak_speed_reconstructed,
                    Throw.accel_source)


def _interval(values) -> dict:
    low, high, reconstructed, accel_source = values
    return {"peak_speed_low_mps": low, "peak_speed_high_mps": high,
            "peak_speed_reconstructed": None if reconstructed is None else bool(reconstructed),
            "accel_source": accel_source}

"""Trends per athlete and squad comparison, read from the summaries (crud/summaries.py).

Nothing here reads an athlete's whole history: per-day and per-implement numbers, bests and the
squad board combine summary cells (their number grows with training days, not throws), and the
per-throw list of a trend is the latest `max_throws` throws under the filters (one index range).
The shapes are `schemas.AthleteTrends` and `schemas.SquadComparison` (tests validate them).
"""

from __future__ import annotations

import datetime as dt
import functools
import math
import uuid
from collections import defaultdict
from collections.abc import Mapping, Sequence

import numpy as np
from sqlalchemy import String, bindparam, cast, select, union_all
from sqlalchemy.orm import Session

from moladis.app.crud.summaries import (
    CELL_COLUMNS,
    COUNTED,
    EVERY_IMPLEMENT_G,
    MEASURED_SOURCES,
    MS_PER_DAY,
    best_cell,
    combine_rows,
    hist_quantiles,
    implement_grams,
    month_days,
    month_of_day,
    slope_per_day,
    source_reconstructed,
)
from moladis.app.crud.fastsql import Prebuilt, raw_together, read_only
from moladis.app.crud.throws import apply_filters
from moladis.app.models import (Athlete, AthleteDaySummary, AthleteDayTotal, AthleteMonthSummary, AthleteSummary,
                                Throw, unix_ms)

# A trend lists its latest throws one by one (the chart's points); everything older is in its
# per-day and per-implement numbers. Bounded, so the answer does not grow with the history: 200
# throws are 4-10 sessions of a thrower, and a ~70 kB answer (500 made it 190 kB and doubled the
# JSON encoding and datetime formatting; bench/server.md).
TREND_THROWS = 200


def iso_utc(ms: int) -> str:
    """The same text pydantic writes for an aware UTC datetime."""
    return dt.datetime.fromtimestamp(ms / 1000.0, dt.UTC).isoformat().replace("+00:00", "Z")


def iso_utc_many(ms: Sequence[int]) -> list[str]:
    """iso_utc of many instants at once (numpy formats them: a trend's 200 throws in a tenth
    of the time datetime.isoformat takes one by one). Whole seconds have no fraction, as there."""
    at = np.asarray(ms, dtype=np.int64).astype("datetime64[ms]")
    text = np.datetime_as_string(at, unit="us")
    whole = at.astype(np.int64) % 1000 == 0
    if whole.any():
        text = np.where(whole, np.datetime_as_string(at, unit="s"), text)
    return [t + "Z" for t in text.tolist()]


def iso_days(days: Sequence[int]) -> list[str]:
    """Days since 1970-01-01 as ISO dates."""
    return np.datetime_as_string(np.asarray(days, dtype=np.int64).astype("datetime64[D]")).tolist()


def uuid_text(value: object) -> str:
    """Throw ids as canonical UUID text (PostgreSQL answers uuid, SQLite 32 hex digits)."""
    if isinstance(value, uuid.UUID):
        return str(value)
    text = str(value)
    if len(text) == 32:
        return f"{text[:8]}-{text[8:12]}-{text[12:16]}-{text[16:20]}-{text[20:]}"
    return text


def uuid_texts(values: Sequence[object]) -> list[str]:
    """uuid_text of many ids (a trend's 200 throws): the common cases without a call each."""
    out = []
    for value in values:
        text = value if type(value) is str else str(value)
        out.append(f"{text[:8]}-{text[8:12]}-{text[12:16]}-{text[16:20]}-{text[20:]}" if len(text) == 32 else text)
    return out


def rolling_max(values: np.ndarray, n: int) -> np.ndarray:
    """Best of the last `n` values at each position (fewer at the start)."""
    if len(values) == 0:
        return values
    padded = np.concatenate([np.full(n - 1, -np.inf), values])
    return np.lib.stride_tricks.sliding_window_view(padded, n).max(axis=1)


def _mean(total: float, count: int) -> float:
    return float(total / count)


def _day(date: dt.date) -> int:
    return unix_ms(dt.datetime.combine(date, dt.time(), dt.UTC)) // MS_PER_DAY


def cell_filters(table, *, date_from: dt.date | None, date_to: dt.date | None,  # noqa: ANN001
                 implement_kg: float | None, measured_only: bool) -> list:
    """The trend/board filters on summary cells (the same meaning as throws.apply_filters)."""
    out = []
    if measured_only:
        out.append(table.source.in_(MEASURED_SOURCES))
    if implement_kg is not None:
        out.append(table.implement_g == implement_grams(implement_kg))
    if date_from is not None:
        out.append(table.day >= _day(date_from))
    if date_to is not None and date_to < dt.date.max:
        out.append(table.day <= _day(date_to))
    return out


def range_parts(date_from: dt.date | None, date_to: dt.date | None) -> list[tuple[type, list]]:
    """A date range as summary tables and conditions on them: the whole months inside it from
    the month cells, the days of a partial month at either end from the day cells. So a
    board over Mar-Sep reads 7 cells per (implement, source) and not 214, whatever the number
    of throws (a day cell per training day and combination would grow with the history)."""
    D, M = AthleteDaySummary, AthleteMonthSummary
    lo = None if date_from is None else _day(date_from)
    hi = None if date_to is None or date_to >= dt.date.max else _day(date_to)
    m0 = None if lo is None else month_of_day(lo) + (month_days(month_of_day(lo))[0] != lo)
    m1 = None if hi is None else month_of_day(hi) - (month_days(month_of_day(hi))[1] != hi)
    if m0 is not None and m1 is not None and m0 > m1:  # no whole month inside: days only
        return [(D, [D.day.between(lo, hi)])]
    months = [c for c in (None if m0 is None else M.month >= m0, None if m1 is None else M.month <= m1) if c is not None]
    parts = [(M, months)]
    if m0 is not None and lo < month_days(m0)[0]:
        parts.append((D, [D.day >= lo, D.day < month_days(m0)[0]]))
    if m1 is not None and hi > month_days(m1)[1]:
        parts.append((D, [D.day > month_days(m1)[1], D.day <= hi]))
    return parts


def cell_column(table, name: str):  # noqa: ANN001, ANN201
    """A summary column to read; the best throw's id as text (uuid_text shapes it): building a
    uuid.UUID for each of a board's hundreds of cells cost more than the query."""
    column = getattr(table, name)
    return cast(column, String) if name == "best_throw_id" else column


def ranged_cells(columns: Sequence[str], athlete_where, *, date_from: dt.date | None,  # noqa: ANN001
                 date_to: dt.date | None, implement_kg: float | None, measured_only: bool):  # noqa: ANN201
    """One statement for the cells of a date range (range_parts), `columns` of each; athlete_where(table)
    is the condition on the athlete."""
    selects = [select(*(cell_column(t, c) for c in columns)).where(
        athlete_where(t), *conditions,
        *cell_filters(t, date_from=None, date_to=None, implement_kg=implement_kg, measured_only=measured_only))
        for t, conditions in range_parts(date_from, date_to)]
    return selects[0] if len(selects) == 1 else union_all(*selects)


def best_point(cell: Mapping, implement_kg: float, source: str) -> dict:
    """A summary cell's best throw as a trend point (with its interval: a link to the throw)."""
    return {
        "throw_id": uuid_text(cell["best_throw_id"]), "captured_at": iso_utc(cell["best_unix_ms"]),
        "implement_kg": implement_kg, "peak_speed_mps": cell["best_mps"],
        "peak_speed_low_mps": cell["best_low_mps"], "peak_speed_high_mps": cell["best_high_mps"],
        "peak_speed_reconstructed": source_reconstructed(source), "accel_source": cell["best_accel_source"],
    }


def athlete_trends(
    db: Session,
    *,
    athlete: Athlete,
    rolling_n: int,
    date_from: dt.date | None = None,
    date_to: dt.date | None = None,
    implement_kg: float | None = None,
    measured_only: bool = False,
    max_throws: int = TREND_THROWS,
) -> dict:
    filters = dict(date_from=date_from, date_to=date_to, implement_kg=implement_kg, measured_only=measured_only)
    key = {"athlete_id": athlete.id}
    with read_only(db) as conn:  # the three reads in one round trip on PostgreSQL (raw_together)
        per_day, cell_rows, latest_rows = raw_together(
            conn, (_per_day_statement(**filters), key), (_cells_statement(BEST_CELL_COLUMNS, "athlete", **filters), key),
            (_latest_statement(max_throws + rolling_n - 1, **filters), key))
    by_implement, personal_best, count = _implement_bests(cell_rows)
    per_throw, rolling = _latest_throws(latest_rows, rolling_n, max_throws)
    return {
        "athlete_id": athlete.id,
        "count": count,
        "rolling_n": rolling_n,
        "personal_best": personal_best,
        "per_throw": per_throw,
        "rolling_best_mps": rolling,
        "per_day": [  # a few hundred days: no call per day (the same values as _mean)
            {"date": date, "count": int(n), "best_peak_speed_mps": best, "mean_peak_speed_mps": float(total / n)}
            for (_, n, total, best), date in zip(per_day, iso_days([r[0] for r in per_day]), strict=True)
        ],
        "by_implement": by_implement,
    }


# Statements built once per distinct filter and reused with the athlete as a bound parameter:
# building a statement and its cache key cost ~0.9 ms a query, more than running it (SQLite, a
# 209-row read: 2.3 ms built each time, 1.3 ms reused; bench_cprofile.py). They run through the
# driver (crud/fastsql.py) and are read as the driver's plain values: the columns are numbers,
# text and blobs, and booleans are read with bool().
STATEMENTS_KEPT = 256


@functools.lru_cache(maxsize=STATEMENTS_KEPT)
def _per_day_statement(*, date_from: dt.date | None, date_to: dt.date | None, implement_kg: float | None,
                       measured_only: bool) -> Prebuilt:
    """A trend's per-day line: one row a day (the per-day totals, whatever the filter)."""
    T = AthleteDayTotal
    where = [T.athlete_id == bindparam("athlete_id"), T.measured_only == measured_only,
             T.implement_g == (EVERY_IMPLEMENT_G if implement_kg is None else implement_grams(implement_kg))]
    if date_from is not None:
        where.append(T.day >= _day(date_from))
    if date_to is not None and date_to < dt.date.max:
        where.append(T.day <= _day(date_to))
    return Prebuilt(select(T.day, T.throw_count, T.speed_sum_mps, T.best_mps).where(*where).order_by(T.day))


@functools.lru_cache(maxsize=STATEMENTS_KEPT)
def _latest_statement(limit: int, *, date_from: dt.date | None, date_to: dt.date | None,
                      implement_kg: float | None, measured_only: bool) -> Prebuilt:
    stmt = select(cast(Throw.id, String), Throw.captured_unix_ms, Throw.implement_kg, Throw.peak_speed_mps,
                  *INTERVAL_COLUMNS).where(Throw.athlete_id == bindparam("athlete_id"), COUNTED)
    stmt = apply_filters(stmt, date_from=date_from, date_to=date_to, implement_kg=implement_kg,
                         measured_only=measured_only)
    return Prebuilt(stmt.order_by(Throw.captured_unix_ms.desc(), Throw.id.desc()).limit(limit))


SCOPES = {  # whose cells: one athlete, or every athlete of a squad (bound parameters)
    "athlete": lambda t: t.athlete_id == bindparam("athlete_id"),
    "squad": lambda t: t.athlete_id.in_(select(Athlete.id).where(Athlete.squad_id == bindparam("squad_id"))),
}


@functools.lru_cache(maxsize=STATEMENTS_KEPT)
def _cells_statement(columns: tuple[str, ...], scope: str, *, date_from: dt.date | None, date_to: dt.date | None,
                     implement_kg: float | None, measured_only: bool) -> Prebuilt:
    """`columns` of the summary cells of a scope under the filters: the all-time cells, or
    with a date range the month and day cells that make it up (range_parts)."""
    if date_from is None and date_to is None:
        T = AthleteSummary
        return Prebuilt(select(*(cell_column(T, c) for c in columns)).where(SCOPES[scope](T), *cell_filters(
            T, date_from=None, date_to=None, implement_kg=implement_kg, measured_only=measured_only)))
    return Prebuilt(ranged_cells(columns, SCOPES[scope], date_from=date_from, date_to=date_to,
                                 implement_kg=implement_kg, measured_only=measured_only))


BEST_CELL_COLUMNS = ("implement_g", "source", "throw_count", "speed_sum_mps", "best_mps", "best_throw_id",
                     "best_unix_ms", "best_low_mps", "best_high_mps", "best_accel_source")
BOARD_CELL_COLUMNS = ("athlete_id", "source", *CELL_COLUMNS)
SQUAD_ATHLETES = Prebuilt(select(Athlete.id, Athlete.name).where(Athlete.squad_id == bindparam("squad_id"))
                          .order_by(Athlete.id))


def _implement_bests(cell_rows: list[tuple]) -> tuple[list[dict], dict | None, int]:
    """Per implement: count, mean, the best throw (measured or not: marked), the best measured
    one and the measured / reconstructed counts; and the personal best over them all. From the
    BEST_CELL_COLUMNS of the athlete's cells under the filters: without a date range the
    all-time cells (a few rows); with one, its month and day cells."""
    cells = [dict(zip(BEST_CELL_COLUMNS, r, strict=True)) for r in cell_rows]
    groups: dict[int, list[Mapping]] = defaultdict(list)
    for c in cells:
        groups[c["implement_g"]].append(c)
    out, total = [], 0
    for g, cells in sorted(groups.items()):
        kg = g / 1000.0
        n = sum(int(c["throw_count"]) for c in cells)
        best = best_cell(cells)
        measured = [c for c in cells if c["source"] in MEASURED_SOURCES]
        best_measured = best_cell(measured) if measured else None
        entry = {
            "implement_kg": kg, "count": n, "best_peak_speed_mps": best["best_mps"],
            "mean_peak_speed_mps": _mean(math.fsum(c["speed_sum_mps"] for c in cells), n),
            "measured_count": sum(int(c["throw_count"]) for c in measured),
            "reconstructed_count": sum(int(c["throw_count"]) for c in cells if c["source"] == "reconstructed"),
            "best": best_point(best, kg, best["source"]),
            "best_measured": None if best_measured is None else best_point(best_measured, kg, best_measured["source"]),
        }
        out.append(entry)
        total += n
    if not out:
        return out, None, 0
    overall = best_cell([c for cells in groups.values() for c in cells])
    return out, best_point(overall, overall["implement_g"] / 1000.0, overall["source"]), total


def _latest_throws(latest_rows: list[tuple], rolling_n: int, max_throws: int) -> tuple[list[dict], list[float]]:
    """The latest `max_throws` throws, oldest first, and the rolling best aligned with them,
    from the rows of _latest_statement (newest first, with rolling_n - 1 throws before them, so
    the first one's rolling best is exact)."""
    rows = list(latest_rows)[::-1]
    speeds = np.array([r[3] for r in rows], dtype=float)
    rolling = rolling_max(speeds, rolling_n).tolist()
    shown = rows[-max_throws:]
    per_throw = [
        {"throw_id": throw_id, "captured_at": at, "implement_kg": r[2], "peak_speed_mps": r[3],
         "peak_speed_low_mps": r[4], "peak_speed_high_mps": r[5],
         "peak_speed_reconstructed": None if r[6] is None else bool(r[6]), "accel_source": r[7]}
        for r, at, throw_id in zip(shown, iso_utc_many([r[1] for r in shown]), uuid_texts([r[0] for r in shown]),
                                   strict=True)
    ]
    return per_throw, rolling[len(rows) - len(shown):]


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
    """Each athlete's distribution and best from the all-time cells (a date range: the month
    and day cells of it). Quartiles come from the cells' speed histograms: within HIST_BIN_MPS
    of exact."""
    stmt = _cells_statement(BOARD_CELL_COLUMNS, "squad", date_from=date_from, date_to=date_to,
                            implement_kg=implement_kg, measured_only=measured_only)
    with read_only(db) as conn:  # one round trip on PostgreSQL (raw_together)
        athletes, cell_rows = raw_together(conn, (SQUAD_ATHLETES, {"squad_id": squad_id}), (stmt, {"squad_id": squad_id}))
    groups: dict[int, list[tuple]] = defaultdict(list)
    sources: dict[int, list[str]] = defaultdict(list)
    for r in cell_rows:  # plain tuples: a board combines hundreds of cells
        groups[r[0]].append(r[2:])
        sources[r[0]].append(r[1])
    out, leaders = [], []
    for athlete_id, name in athletes:
        cells = groups.get(athlete_id)
        if not cells:
            out.append(_empty_distribution(athlete_id, name))
            continue
        total, at = combine_rows(cells)
        n, lo, hi = total["throw_count"], total["speed_min_mps"], total["best_mps"]
        merged = (total["hist_first_bin"], np.frombuffer(total["hist_counts"], dtype="<u4").astype(np.int64))
        q1, med, q3 = hist_quantiles(merged, (0.25, 0.5, 0.75), n=n, lo=lo, hi=hi)
        out.append({
            "athlete_id": athlete_id, "name": name, "count": n, "best_peak_speed_mps": hi,
            "mean_peak_speed_mps": _mean(total["speed_sum_mps"], n), "min_peak_speed_mps": lo,
            "p25_peak_speed_mps": q1, "median_peak_speed_mps": med, "p75_peak_speed_mps": q3,
            "max_peak_speed_mps": hi, "trend_slope_mps_per_day": slope_per_day(total),
        })
        leaders.append((hi, athlete_id, name, {**total, "source": sources[athlete_id][at]}))
    leaders.sort(key=lambda e: (-e[0], e[1]))
    board = [
        {"rank": i + 1, "athlete_id": a, "name": n, "best_peak_speed_mps": b,
         "best_throw_id": uuid_text(c["best_throw_id"]),
         **_interval((c["best_low_mps"], c["best_high_mps"], source_reconstructed(c["source"]),
                      c["best_accel_source"]))}
        for i, (b, a, n, c) in enumerate(leaders)
    ]
    return {"squad_id": squad_id, "athletes": out, "leaderboard": board}


# Every row that shows a peak speed also says where the true peak may lie, and whether it was
# reconstructed from a clipped accelerometer (NULL on rows not yet reprocessed by moladis-1.5).
INTERVAL_COLUMNS = (Throw.peak_speed_low_mps, Throw.peak_speed_high_mps, Throw.peak_speed_reconstructed,
                    Throw.accel_source)


def _interval(values: Sequence) -> dict:
    low, high, reconstructed, accel_source = values
    return {"peak_speed_low_mps": low, "peak_speed_high_mps": high,
            "peak_speed_reconstructed": None if reconstructed is None else bool(reconstructed),
            "accel_source": accel_source}

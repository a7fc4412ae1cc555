"""Per-athlete summaries of the throws that count, kept in the transaction of every write.

Why: a trend, a best or the squad board used to read every throw of every athlete on every
request, so it grew with the history (issue 25). Now they read summary cells (models.py):

- `athlete_day_summaries`: one athlete, one UTC day, one implement, one peak source. Trends and
  date-filtered views read these; their number grows with training days, not with throws.
- `athlete_month_summaries`: the day cells of a calendar month combined. A date-ranged view
  reads whole months here and the days of a partial month at either end from the day cells.
- `athlete_day_totals`: a trend's per-day line, one row per athlete, day and filter (every
  implement or one; every peak source or the measured ones), summed from the day cells.
- `athlete_summaries`: the same of all time, combined from the month cells. The squad board,
  per-implement bests and the measured / reconstructed split read a handful of these per athlete.

How they stay right: an ORM `after_flush` hook sees every throw inserted, changed or deleted
through a Session (upload, edit, move, delete, reprocess, demo seed, tests) and, at the commit of
that same transaction, recomputes the day cells it touched from the throws themselves, then
their month cells from the day cells and the all-time cells from the month cells. Recomputing
(not adding and subtracting) means a cell can never drift. One exception, exact by construction:
a day whose only change is one inserted throw (an upload) that sorts after every throw of its day
cell has that throw added to the cell (`added_cell`: a day cell's sums are left folds in (time,
id) order, so adding to the stored sum is what a recount computes), and its month and all-time
cells combined again from the cells beside them; any other case is recounted. Writers of one athlete are serialised (PostgreSQL: a row lock on the athlete, taken
after the throw's own write, so the recount sees every committed throw; SQLite: one writer at a
time already). Writes that bypass the ORM (bulk loads) call `rebuild`, which is also the
maintenance command (`moladis summaries rebuild`) and the reference the tests compare with.

Which throws count is ONE filter, `COUNTED`: every summary and every per-throw list of the
statistics uses it. A flag that keeps throws out of bests and boards (simulated, unverified)
goes there, and then `moladis summaries rebuild` (or a migration calling `rebuild`) recounts.
"""

from __future__ import annotations

import argparse
import math
import uuid
from collections import defaultdict
from collections.abc import Iterable, Mapping, Sequence

import numpy as np
from sqlalchemy import and_, bindparam, Connection, delete, event, inspect, or_, select
from sqlalchemy.orm import Session

from moladis.app.crud.bounds import MAX_SPEED_MPS
from moladis.app.crud.fastsql import Prebuilt, rows_together, run_together, together
from moladis.app.models import Athlete, AthleteDaySummary, AthleteDayTotal, AthleteMonthSummary, AthleteSummary, Throw

# THE rule for which throws enter trends, bests and the squad board. Uploads are bounds-checked
# (crud/bounds.py), but rows stored before that, or written by other means, may hold NaN,
# infinities or absurd values (PostgreSQL orders NaN above every number, so BETWEEN excludes it).
# issue 23: throws of the web app's simulated device never enter a statistic.
# issue 24 row 11: a throw counts when its device signed it (SPEC 13), or a coach included it
# (a coach's own upload does; an athlete's unsigned upload does not until its coach says so).
COUNTED = and_(Throw.peak_speed_mps.between(0.0, MAX_SPEED_MPS), Throw.simulated.is_(False),
               or_(Throw.verification == "verified", Throw.include_unverified.is_(True)))
# `counted` is the same rule in Python (an upload's throw added without a recount): change both.
# The throws columns COUNTED reads: the migration adding the last of them recounts (0010).
COUNTED_COLUMNS = ("peak_speed_mps", "simulated", "verification", "include_unverified")

MS_PER_DAY = 86_400_000
SUMMARY_EPOCH_MS = 1_735_689_600_000  # 2025-01-01T00:00Z: slope sums in days from here
HIST_BIN_MPS = 0.02  # quartiles from the histogram are within one bin of the exact ones
MEASURED_SOURCES = ("imu", "highg")
SOURCES = ("imu", "highg", "reconstructed", "unknown")

THROW_COLUMNS = (Throw.id, Throw.captured_unix_ms, Throw.implement_kg, Throw.peak_speed_mps,
                 Throw.peak_speed_low_mps, Throw.peak_speed_high_mps, Throw.peak_speed_reconstructed,
                 Throw.accel_source)
CELL_COLUMNS = ("throw_count", "speed_sum_mps", "speed_min_mps", "best_mps", "best_throw_id", "best_unix_ms",
                "best_low_mps", "best_high_mps", "best_accel_source", "t_sum_d", "t2_sum_d2", "tv_sum_d_mps",
                "first_unix_ms", "last_unix_ms", "hist_first_bin", "hist_counts")
DAY_KEY = ("athlete_id", "day", "implement_g", "source")
TOTAL_KEY = ("athlete_id", "implement_g", "measured_only", "day")
TOTAL_COLUMNS = ("throw_count", "speed_sum_mps", "best_mps")
EVERY_IMPLEMENT_G = 0  # a per-day total over every implement (no implement weighs 0 g)
MONTH_KEY = ("athlete_id", "month", "implement_g", "source")
ALL_KEY = ("athlete_id", "implement_g", "source")


def peak_source(reconstructed: bool | None, accel_source: str | None) -> str:
    """"imu" (nothing clipped), "highg" (the add-on measured through the clip), "reconstructed"
    (an estimate from a clipped IMU), "unknown" (a row not reprocessed since moladis-1.5)."""
    if reconstructed is None:
        return "unknown"
    if reconstructed:
        return "reconstructed"
    return "highg" if accel_source == "highg" else "imu"


def source_reconstructed(source: str) -> bool | None:
    return None if source == "unknown" else source == "reconstructed"


def implement_grams(kg: float) -> int:
    return int(round(kg * 1000.0))


def day_of(unix_ms: int) -> int:
    return int(unix_ms) // MS_PER_DAY


def month_of_day(day: int) -> int:
    """The calendar month (months since 1970-01, UTC) of a day (days since 1970-01-01)."""
    return int(np.datetime64(int(day), "D").astype("datetime64[M]").astype(np.int64))


def month_days(month: int) -> tuple[int, int]:
    """The first and the last day of a month (days since 1970-01-01)."""
    first = np.datetime64(int(month), "M").astype("datetime64[D]").astype(np.int64)
    after = np.datetime64(int(month) + 1, "M").astype("datetime64[D]").astype(np.int64)
    return int(first), int(after) - 1


# --- cells -----------------------------------------------------------------------------------
def _id_text(value: object) -> str:
    return value.hex if isinstance(value, uuid.UUID) else str(value).replace("-", "")


SOURCE_CODE = {s: i for i, s in enumerate(SOURCES)}


def throw_cells(rows: Sequence[Sequence]) -> dict[tuple[int, int, str], dict]:
    """Day cells {(day, implement_g, source): columns} of throw rows (THROW_COLUMNS order).
    Vectorised (a rebuild counts 500,000 throws); each cell's throws are taken in (time, id)
    order, so a cell counted in a refresh and in a rebuild has the very same sums."""
    if not rows:
        return {}
    ids = np.array([_id_text(r[0]) for r in rows])
    ms = np.array([r[1] for r in rows], dtype=np.int64)
    grams = np.rint(np.array([r[2] for r in rows], dtype=float) * 1000.0).astype(np.int64)
    speeds = np.array([r[3] for r in rows], dtype=float)
    src = np.array([SOURCE_CODE[peak_source(r[6], r[7])] for r in rows], dtype=np.int64)
    day = ms // MS_PER_DAY
    order = np.lexsort((ids, ms, src, grams, day))
    ms, grams, speeds, src, day = ms[order], grams[order], speeds[order], src[order], day[order]
    n = len(order)
    change = np.ones(n, dtype=bool)
    change[1:] = (np.diff(day) != 0) | (np.diff(grams) != 0) | (np.diff(src) != 0)
    starts = np.flatnonzero(change)
    ends = np.append(starts[1:], n)
    counts = ends - starts
    best = np.maximum.reduceat(speeds, starts)
    cell_of = np.repeat(np.arange(len(starts)), counts)
    hits = np.flatnonzero(speeds == best[cell_of])
    _, first_hit = np.unique(cell_of[hits], return_index=True)
    best_at = order[hits[first_hit]]  # the earliest best of each cell, as an index into rows
    t_d = (ms - SUMMARY_EPOCH_MS) / MS_PER_DAY
    sums = {name: _folded(values, starts, counts) for name, values in (
        ("speed_sum_mps", speeds), ("t_sum_d", t_d), ("t2_sum_d2", t_d * t_d), ("tv_sum_d_mps", t_d * speeds))}
    minimum = np.minimum.reduceat(speeds, starts)
    bins = np.floor(speeds / HIST_BIN_MPS).astype(np.int64)
    first_bins = np.minimum.reduceat(bins, starts)
    cells = {}
    for c, (a, b) in enumerate(zip(starts.tolist(), ends.tolist(), strict=True)):
        r = rows[int(best_at[c])]
        cells[(int(day[a]), int(grams[a]), SOURCES[int(src[a])])] = {
            "throw_count": b - a, "speed_sum_mps": float(sums["speed_sum_mps"][c]),
            "speed_min_mps": float(minimum[c]), "best_mps": float(best[c]), "best_throw_id": _as_uuid(r[0]),
            "best_unix_ms": int(r[1]), "best_low_mps": r[4], "best_high_mps": r[5], "best_accel_source": r[7],
            "t_sum_d": float(sums["t_sum_d"][c]), "t2_sum_d2": float(sums["t2_sum_d2"][c]),
            "tv_sum_d_mps": float(sums["tv_sum_d_mps"][c]), "first_unix_ms": int(ms[a]), "last_unix_ms": int(ms[b - 1]),
            "hist_first_bin": int(first_bins[c]),
            "hist_counts": np.bincount(bins[a:b] - first_bins[c]).astype("<u4").tobytes(),
        }
    return cells


def _folded(values: np.ndarray, starts: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """Each cell's sum as a left fold, ((0 + v0) + v1) + ..., in the cells' (time, id) order:
    then a throw that sorts last in its cell adds to the stored sum and gives the very value a
    recount gives (`added_cell`). np.add.reduceat sums pairwise, which no stored sum can extend."""
    out = np.zeros(len(starts))
    for k in range(int(counts.max(initial=0))):  # vectorised over the cells, one step per position
        live = np.flatnonzero(counts > k)
        out[live] += values[starts[live] + k]
    return out


def added_cell(cell: Mapping | None, row: Sequence, key: tuple[int, int, str]) -> dict | None:
    """The day cell `key` with one more counted throw `row` (THROW_COLUMNS order), equal to what
    `throw_cells` counts from all of them: exact when the throw sorts last in the cell, after
    every throw there (a later millisecond); None otherwise (the caller recounts)."""
    if cell is None:
        return throw_cells([row])[key]
    ms, speed = int(row[1]), float(row[3])
    if ms <= cell["last_unix_ms"]:
        return None  # earlier, or the same millisecond (then the order is the ids')
    t_d = (ms - SUMMARY_EPOCH_MS) / MS_PER_DAY
    out = dict(cell)
    out["throw_count"] = cell["throw_count"] + 1
    out["speed_sum_mps"] = cell["speed_sum_mps"] + speed
    out["speed_min_mps"] = min(cell["speed_min_mps"], speed)
    out["t_sum_d"] = cell["t_sum_d"] + t_d
    out["t2_sum_d2"] = cell["t2_sum_d2"] + t_d * t_d
    out["tv_sum_d_mps"] = cell["tv_sum_d_mps"] + t_d * speed
    out["last_unix_ms"] = ms
    if speed > cell["best_mps"]:  # a tie keeps the earlier best
        out.update(best_mps=speed, best_throw_id=_as_uuid(row[0]), best_unix_ms=ms, best_low_mps=row[4],
                   best_high_mps=row[5], best_accel_source=row[7])
    b = int(math.floor(speed / HIST_BIN_MPS))
    counts = np.frombuffer(cell["hist_counts"], dtype="<u4").astype(np.int64)
    first = min(cell["hist_first_bin"], b)
    grown = np.zeros(max(cell["hist_first_bin"] + len(counts), b + 1) - first, dtype=np.int64)
    grown[cell["hist_first_bin"] - first:cell["hist_first_bin"] - first + len(counts)] = counts
    grown[b - first] += 1
    out["hist_first_bin"], out["hist_counts"] = first, grown.astype("<u4").tobytes()
    return out


def insert_cells(conn: Connection, table: type, rows: list[dict]) -> None:
    """Cells through the driver's executemany (a rebuild writes ~200,000; the ORM's per-row
    parameter work would take minutes), with the values SQLAlchemy itself would bind."""
    if rows:
        conn.exec_driver_sql(*_cell_insert(conn, table, rows))


def _cell_insert(conn: Connection, table: type, rows: list[dict]) -> tuple[str, list[tuple]]:
    keys = {AthleteDaySummary: DAY_KEY, AthleteMonthSummary: MONTH_KEY, AthleteSummary: ALL_KEY}[table]
    names = (*keys, *CELL_COLUMNS)
    sqlite = conn.dialect.name == "sqlite"
    mark = "?" if conn.dialect.paramstyle == "qmark" else "%s"
    sql = f"INSERT INTO {table.__tablename__} ({', '.join(names)}) VALUES ({', '.join([mark] * len(names))})"
    return sql, [tuple(r["best_throw_id"].hex if (k == "best_throw_id" and sqlite) else r[k] for k in names)
                 for r in rows]


def day_totals(cells: Mapping[tuple[int, int, str], Mapping]) -> dict[tuple[int, int, bool], dict]:
    """The per-day totals {(day, implement_g or EVERY_IMPLEMENT_G, measured_only): columns} of
    day cells {(day, implement_g, source): cell}. The sum is exact (math.fsum), so totals made
    from the same cells in any order are equal to the last bit."""
    groups: dict[tuple[int, int, bool], list[Mapping]] = defaultdict(list)
    for (day, grams, source), cell in cells.items():
        for g in (EVERY_IMPLEMENT_G, grams):
            groups[(day, g, False)].append(cell)
            if source in MEASURED_SOURCES:
                groups[(day, g, True)].append(cell)
    return {key: {"throw_count": sum(int(c["throw_count"]) for c in group),
                  "speed_sum_mps": math.fsum(c["speed_sum_mps"] for c in group),
                  "best_mps": max(c["best_mps"] for c in group)}
            for key, group in sorted(groups.items())}


def insert_total_rows(conn: Connection, rows: list[dict]) -> None:
    if rows:
        conn.exec_driver_sql(*_total_insert(conn, rows))


def _total_insert(conn: Connection, rows: list[dict]) -> tuple[str, list[tuple]]:
    names = (*TOTAL_KEY, *TOTAL_COLUMNS)
    mark = "?" if conn.dialect.paramstyle == "qmark" else "%s"
    sql = (f"INSERT INTO {AthleteDayTotal.__tablename__} ({', '.join(names)}) "
           f"VALUES ({', '.join([mark] * len(names))})")
    return sql, [tuple(r[k] for k in names) for r in rows]


def _as_uuid(value: object) -> uuid.UUID:
    return value if isinstance(value, uuid.UUID) else uuid.UUID(str(value))


def merge_hist(cells: Sequence[Mapping]) -> tuple[int, np.ndarray]:
    """(first bin, counts) of the cells' histograms added together."""
    return merge_hist_blobs([c["hist_first_bin"] for c in cells], [c["hist_counts"] for c in cells])


def merge_hist_blobs(first_bins: Sequence[int], blobs: Sequence[bytes]) -> tuple[int, np.ndarray]:
    """merge_hist of the cells' hist_first_bin and hist_counts columns (one bincount, not a
    loop: a date-ranged squad board adds hundreds of cells)."""
    firsts = np.array(first_bins, dtype=np.int64)
    lengths = np.array([len(b) // 4 for b in blobs], dtype=np.int64)
    counts = np.frombuffer(b"".join(blobs), dtype="<u4")
    lo = int(firsts.min())
    starts = np.cumsum(lengths) - lengths  # where each cell's counts begin in `counts`
    positions = np.arange(len(counts)) - np.repeat(starts, lengths) + np.repeat(firsts - lo, lengths)
    size = int((firsts + lengths).max()) - lo
    return lo, np.bincount(positions, weights=counts, minlength=size).astype(np.int64)


def best_cell(cells: Sequence[Mapping]) -> Mapping:
    """The cell holding the best throw: the fastest, the earliest on a tie (then the lowest id)."""
    top = max(cells, key=lambda c: (c["best_mps"], -c["best_unix_ms"]))
    ties = [c for c in cells if c["best_mps"] == top["best_mps"] and c["best_unix_ms"] == top["best_unix_ms"]]
    return top if len(ties) == 1 else min(ties, key=lambda c: _id_order(c["best_throw_id"]))


BEST_COLUMNS = ("best_mps", "best_throw_id", "best_unix_ms", "best_low_mps", "best_high_mps", "best_accel_source")
_AT = {c: i for i, c in enumerate(CELL_COLUMNS)}


def combine(cells: Sequence[Mapping]) -> dict:
    """Cells of one athlete as one: the same columns as a cell."""
    return combine_rows([tuple(c[k] for k in CELL_COLUMNS) for c in cells])[0]


def combine_rows(rows: Sequence[Sequence]) -> tuple[dict, int]:
    """Cells (tuples in CELL_COLUMNS order) as one, and the index of the row holding the best.
    Column by column (a board combines hundreds of cells per request). Sums are exact to the
    last bit (math.fsum), so a cell combined from others equals one counted afresh, in any order."""
    cols = list(zip(*rows, strict=True))
    best_mps = max(cols[_AT["best_mps"]])
    tied = [i for i, v in enumerate(cols[_AT["best_mps"]]) if v == best_mps]
    at = tied[0] if len(tied) == 1 else min(tied, key=lambda i: (rows[i][_AT["best_unix_ms"]],
                                                                 _id_order(rows[i][_AT["best_throw_id"]])))
    first_bin, counts = merge_hist_blobs(cols[_AT["hist_first_bin"]], cols[_AT["hist_counts"]])
    best = rows[at]
    return {
        "throw_count": sum(cols[_AT["throw_count"]]),
        "speed_sum_mps": math.fsum(cols[_AT["speed_sum_mps"]]),
        "speed_min_mps": min(cols[_AT["speed_min_mps"]]),
        **{k: best[_AT[k]] for k in BEST_COLUMNS},
        "t_sum_d": math.fsum(cols[_AT["t_sum_d"]]),
        "t2_sum_d2": math.fsum(cols[_AT["t2_sum_d2"]]),
        "tv_sum_d_mps": math.fsum(cols[_AT["tv_sum_d_mps"]]),
        "first_unix_ms": min(cols[_AT["first_unix_ms"]]),
        "last_unix_ms": max(cols[_AT["last_unix_ms"]]),
        "hist_first_bin": first_bin, "hist_counts": counts.astype("<u4").tobytes(),
    }, at


def _id_order(value: object) -> int:
    return _as_uuid(value).int


def hist_quantiles(cells_or_merged: tuple[int, np.ndarray], qs: Sequence[float], *, n: int, lo: float,
                   hi: float) -> list[float]:
    """Quantiles (numpy's linear rule) of the values a histogram holds, each value placed evenly
    inside its bin; within HIST_BIN_MPS of the exact ones, clamped to the exact min and max."""
    first_bin, counts = cells_or_merged
    cum = np.cumsum(counts)
    out = []
    for q in qs:
        pos = q * (n - 1)
        k0 = math.floor(pos)
        values = []
        for k in (k0, min(k0 + 1, n - 1)):
            b = int(np.searchsorted(cum, k, side="right"))
            before = int(cum[b - 1]) if b else 0
            v = (first_bin + b + (k - before + 0.5) / int(counts[b])) * HIST_BIN_MPS
            values.append(min(max(v, lo), hi))
        out.append(values[0] + (pos - k0) * (values[1] - values[0]))
    return out


def slope_per_day(cell: Mapping) -> float | None:
    """Least-squares slope of speed over time from the cell's sums; None without a day between
    the first and the last throw (the same rule as a fit over the throws themselves)."""
    n = cell["throw_count"]
    if n < 2 or cell["last_unix_ms"] - cell["first_unix_ms"] < MS_PER_DAY:
        return None
    sxx = cell["t2_sum_d2"] - cell["t_sum_d"] ** 2 / n
    sxy = cell["tv_sum_d_mps"] - cell["t_sum_d"] * cell["speed_sum_mps"] / n
    return float(sxy / sxx) if sxx > 0 else None


# --- keeping them up to date -----------------------------------------------------------------
def _lock_athletes(conn: Connection, athlete_ids: Sequence[int]) -> None:
    """PostgreSQL: one writer of an athlete's summaries at a time, in id order (no deadlock).
    FOR NO KEY UPDATE does not wait for the KEY SHARE lock a throw's foreign key takes."""
    if conn.dialect.name == "postgresql" and len(athlete_ids) == 1:  # an upload: a statement built once
        _LOCK_ONE.raw(conn, athlete_id=athlete_ids[0])
    elif conn.dialect.name == "postgresql" and athlete_ids:
        conn.execute(select(Athlete.id).where(Athlete.id.in_(athlete_ids)).order_by(Athlete.id)
                     .with_for_update(key_share=True)).all()


_LOCK_ONE = Prebuilt(select(Athlete.id).where(Athlete.id == bindparam("athlete_id")).with_for_update(key_share=True))


# The statements of a recount, built once (an upload runs about ten of them under the athlete's
# lock; building each cost more than running it: bench_cprofile.py, issue 25 round 3).
_bp = bindparam
_D, _M, _A = AthleteDaySummary, AthleteMonthSummary, AthleteSummary
_DAY_THROWS = Prebuilt(select(*THROW_COLUMNS).where(
    Throw.athlete_id == _bp("athlete_id"), Throw.captured_unix_ms.between(_bp("first_ms"), _bp("last_ms")), COUNTED))
_DAY_CELLS = Prebuilt(select(_D.day, _D.implement_g, _D.source, *(getattr(_D, c) for c in CELL_COLUMNS)).where(
    _D.athlete_id == _bp("athlete_id"), _D.day == _bp("day")))
_DELETE_DAY = Prebuilt(delete(_D).where(_D.athlete_id == _bp("athlete_id"), _D.day == _bp("day")))
_T = AthleteDayTotal
_DELETE_TOTAL = Prebuilt(delete(_T).where(_T.athlete_id == _bp("athlete_id"), _T.day == _bp("day"),
                                          _T.implement_g == _bp("implement_g")))
_MONTH_DAYS = Prebuilt(select(*(getattr(_D, c) for c in CELL_COLUMNS)).where(
    _D.athlete_id == _bp("athlete_id"), _D.implement_g == _bp("implement_g"), _D.source == _bp("source"),
    _D.day.between(_bp("first"), _bp("last"))).order_by(_D.day))
_DELETE_MONTH = Prebuilt(delete(_M).where(_M.athlete_id == _bp("athlete_id"), _M.month == _bp("month"),
                                          _M.implement_g == _bp("implement_g"), _M.source == _bp("source")))
_ALL_MONTHS = Prebuilt(select(*(getattr(_M, c) for c in CELL_COLUMNS)).where(
    _M.athlete_id == _bp("athlete_id"), _M.implement_g == _bp("implement_g"), _M.source == _bp("source"))
    .order_by(_M.month))
_DELETE_ALL = Prebuilt(delete(_A).where(_A.athlete_id == _bp("athlete_id"), _A.implement_g == _bp("implement_g"),
                                        _A.source == _bp("source")))


# A day's cells (its totals) and its (implement, source)'s cells in the month (the month cell).
_MONTH_CELLS = Prebuilt(select(_D.day, _D.implement_g, _D.source, *(getattr(_D, c) for c in CELL_COLUMNS)).where(
    _D.athlete_id == _bp("athlete_id"), _D.day.between(_bp("first"), _bp("last")),
    or_(_D.day == _bp("day"), and_(_D.implement_g == _bp("implement_g"), _D.source == _bp("source")))))
_ALL_MONTH_CELLS = Prebuilt(select(_M.month, *(getattr(_M, c) for c in CELL_COLUMNS)).where(
    _M.athlete_id == _bp("athlete_id"), _M.implement_g == _bp("implement_g"), _M.source == _bp("source")))


def _update(table: type, keys: tuple[str, ...]) -> Prebuilt:
    return Prebuilt(table.__table__.update().where(*(getattr(table, k) == _bp("k_" + k) for k in keys))
                    .values({c: _bp(c) for c in CELL_COLUMNS}))


_UPDATE_DAY, _UPDATE_MONTH, _UPDATE_ALL = _update(_D, DAY_KEY), _update(_M, MONTH_KEY), _update(_A, ALL_KEY)


def _cell_write(conn: Connection, table: type, update: Prebuilt, key: dict, cell: Mapping,
                existed: bool) -> tuple[str, Sequence | Mapping]:
    """(SQL, the driver's parameters) writing one cell: its UPDATE, or its INSERT if it is new."""
    if existed:
        return update.bound(conn, {**{"k_" + k: v for k, v in key.items()}, **{c: cell[c] for c in CELL_COLUMNS}})
    sql, values = _cell_insert(conn, table, [{**key, **cell}])
    return sql, values[0]


def _totals_upsert(conn: Connection, rows: list[dict]) -> tuple[str, list]:
    """(SQL, parameter sets) writing per-day totals, inserted or replacing the stored row (the
    same ON CONFLICT clause on SQLite and PostgreSQL)."""
    names = (*TOTAL_KEY, *TOTAL_COLUMNS)
    mark = "?" if conn.dialect.paramstyle == "qmark" else "%s"
    sql = (f"INSERT INTO {AthleteDayTotal.__tablename__} ({', '.join(names)}) VALUES ({', '.join([mark] * len(names))})"
           f" ON CONFLICT ({', '.join(TOTAL_KEY)}) DO UPDATE SET "
           + ", ".join(f"{c} = excluded.{c}" for c in TOTAL_COLUMNS))
    return sql, [tuple(r[k] for k in names) for r in rows]


def counted(flags: Sequence) -> bool | None:
    """COUNTED of one throw's (peak_speed_mps, simulated, verification, include_unverified), as
    the database evaluates it; None where a value is missing (the caller recounts)."""
    speed, simulated, verification, include_unverified = flags
    if speed is None or simulated is None or verification is None or include_unverified is None:
        return None
    return bool(0.0 <= speed <= MAX_SPEED_MPS and not simulated and (verification == "verified" or include_unverified))


def _add_throw(conn: Connection, athlete_id: int, day: int, row: Sequence, flags: Sequence,
               lock: bool = False) -> bool:
    """One new throw into its day, month and all-time cells without recounting the day's throws;
    False (nothing written) where that would not give what a recount gives: the caller recounts.
    `lock`: take the athlete's lock here (in the reads' round trip), for a caller that has not.

    The day cell is extended (`added_cell`, exact when the throw sorts last in it); its month and
    all-time cells are combined again from their day and month cells as `_recount` does (their
    sums are exact, math.fsum, so which cells they read in which order does not matter). Two
    round trips on PostgreSQL whatever the history (issue 25 round 10): the lock and both reads
    (the month's day cells, the pair's month cells) go out in one psycopg pipeline, every write
    in another; the day's totals are one upsert (an added throw only adds to them, so no total
    row ever has to go)."""
    is_counted = counted(flags)
    if is_counted is None or not is_counted:
        if lock and is_counted is None:
            _lock_athletes(conn, [athlete_id])  # the caller recounts
        return is_counted is not None  # not counted: the recount would not see it either, no cell moves
    grams, source = implement_grams(float(row[2])), peak_source(row[6], row[7])
    month = month_of_day(day)
    first, last = month_days(month)
    pair = {"athlete_id": athlete_id, "implement_g": grams, "source": source}
    reads = [(_MONTH_CELLS, {"athlete_id": athlete_id, "first": first, "last": last, "day": day,
                             "implement_g": grams, "source": source}), (_ALL_MONTH_CELLS, pair)]
    if lock and conn.dialect.name == "postgresql":
        # In one pipeline the reads still run after the lock is granted, each with its own
        # snapshot (READ COMMITTED): they see every throw committed before the lock was ours.
        reads.insert(0, (_LOCK_ONE, {"athlete_id": athlete_id}))
    answers = rows_together(conn, *reads)
    month_rows, month_cells = answers[-2], answers[-1]
    cells = {(r[0], r[1], r[2]): dict(zip(CELL_COLUMNS, r[3:], strict=True)) for r in month_rows}
    key = (day, grams, source)
    cell = added_cell(cells.get(key), row, key)
    if cell is None:
        return False
    existed = key in cells
    month_existed = any((g, s) == (grams, source) for _, g, s in cells)
    cells[key] = cell
    writes = [_cell_write(conn, AthleteDaySummary, _UPDATE_DAY, {**pair, "day": day}, cell, existed)]
    # the day's totals over every implement and over this one (the others' cells did not move)
    totals = {k: t for k, t in day_totals({k: c for k, c in cells.items() if k[0] == day}).items()
              if k[1] in (EVERY_IMPLEMENT_G, grams)}
    writes.append(_totals_upsert(conn, [{"athlete_id": athlete_id, "day": d, "implement_g": g, "measured_only": m, **t}
                                        for (d, g, m), t in totals.items()]))
    month_cell = combine_rows([tuple(c[k] for k in CELL_COLUMNS) for (d, g, s), c in sorted(cells.items())
                               if (g, s) == (grams, source)])[0]
    writes.append(_cell_write(conn, AthleteMonthSummary, _UPDATE_MONTH, {**pair, "month": month}, month_cell,
                              month_existed))
    months = {r[0]: r[1:] for r in month_cells}
    all_existed = bool(months)  # read before this month's cell was written: any month, this one too
    months[month] = tuple(month_cell[k] for k in CELL_COLUMNS)
    writes.append(_cell_write(conn, AthleteSummary, _UPDATE_ALL, pair,
                              combine_rows([months[m] for m in sorted(months)])[0], all_existed))
    run_together(conn, writes)
    return True


def refresh(conn: Connection, touched: Mapping[int, set[int]],
            added: Mapping[tuple[int, int], Sequence] | None = None) -> None:
    """Recount the day cells {athlete_id: {day, ...}} from the throws, then the month and the
    all-time cells of every (implement, source) those days held before or hold now.

    `added` {(athlete_id, day): (row, counted flags)}: a day whose only change is that one throw
    was inserted (an upload); it is added without a recount where that is exact (`_add_throw`)."""
    athlete_ids = sorted(touched)
    added = added or {}
    # An upload (one athlete, one day, one throw): the lock goes out with the add's reads
    upload = len(athlete_ids) == 1 and len(touched[athlete_ids[0]]) == 1 and len(added) == 1 \
        and (athlete_ids[0], next(iter(touched[athlete_ids[0]]))) in added
    if not upload:
        _lock_athletes(conn, athlete_ids)
    for athlete_id in athlete_ids:
        days = sorted(d for d in sorted(touched[athlete_id])
                      if (athlete_id, d) not in added
                      or not _add_throw(conn, athlete_id, d, *added[(athlete_id, d)], upload))
        if not days:
            continue
        _recount(conn, athlete_id, days)


def _recount(conn: Connection, athlete_id: int, days: Sequence[int]) -> None:
    """Recount one athlete's days from the throws, then the month and all-time cells of every
    (implement, source) whose day cells changed. Four round trips on PostgreSQL however many
    cells (issue 25 round 10, fastsql.together): each step's writes go out with the next step's
    reads, which see them (the statements run in this order, as one by one)."""
    key = {"athlete_id": athlete_id}
    reads = together(conn, [("raw", _DAY_THROWS, {**key, "first_ms": d * MS_PER_DAY,
                                                  "last_ms": (d + 1) * MS_PER_DAY - 1})
                            for d in days] + [("rows", _DAY_CELLS, {**key, "day": d}) for d in days])
    rows = [r for answer in reads[:len(days)] for r in answer]
    before = {(r[0], r[1], r[2]): dict(zip(CELL_COLUMNS, r[3:], strict=True)) for answer in reads[len(days):]
              for r in answer}
    cells = throw_cells(rows)
    changed = {k for k in before.keys() | cells.keys() if before.get(k) != cells.get(k)}
    if not changed:
        return  # a change that moves no number (notes, tags, a session)
    changed_days = sorted({d for d, _, _ in changed})
    steps: list[tuple] = []
    for d in changed_days:
        steps.append(("run", *_DELETE_DAY.bound(conn, {**key, "day": d})))
        # the day's totals: every implement the day held before or holds now, and "all"
        held = {EVERY_IMPLEMENT_G} | {g for day, g, _ in before.keys() | cells.keys() if day == d}
        steps.append(("run", _DELETE_TOTAL.bound(conn, {**key, "day": d, "implement_g": 0})[0],
                      [_DELETE_TOTAL.bound(conn, {**key, "day": d, "implement_g": g})[1] for g in sorted(held)]))
    day_rows = [{**key, "day": d, "implement_g": g, "source": s, **c} for (d, g, s), c in cells.items()
                if d in changed_days]
    if day_rows:
        steps.append(("run", *_cell_insert(conn, AthleteDaySummary, day_rows)))
    totals = day_totals({k: c for k, c in cells.items() if k[0] in changed_days})
    steps.append(("run", *_total_insert(conn, [{**key, "day": d, "implement_g": g, "measured_only": m, **t}
                                                for (d, g, m), t in totals.items()])))
    # Only the month and all-time cells whose day cells changed are recounted (an upload: one of
    # each, from at most 31 day cells and 12 month cells a year).
    months = sorted({(month_of_day(d), g, s) for d, g, s in changed})
    for m, g, s in months:
        first, last = month_days(m)
        steps.append(("rows", _MONTH_DAYS, {**key, "implement_g": g, "source": s, "first": first, "last": last}))
    answers = together(conn, steps)[-len(months):]
    steps = []
    for (m, g, s), month_days_rows in zip(months, answers, strict=True):
        cell_key = {**key, "implement_g": g, "source": s}
        steps.append(("run", *_DELETE_MONTH.bound(conn, {**cell_key, "month": m})))
        if month_days_rows:
            steps.append(("run", *_cell_insert(conn, AthleteMonthSummary, [{**cell_key, "month": m,
                                                                             **combine_rows(month_days_rows)[0]}])))
    pairs = sorted({(g, s) for _, g, s in changed})
    steps += [("rows", _ALL_MONTHS, {**key, "implement_g": g, "source": s}) for g, s in pairs]
    answers = together(conn, steps)[-len(pairs):]
    steps = []
    for (g, s), month_rows in zip(pairs, answers, strict=True):
        cell_key = {**key, "implement_g": g, "source": s}
        steps.append(("run", *_DELETE_ALL.bound(conn, cell_key)))
        if month_rows:
            steps.append(("run", *_cell_insert(conn, AthleteSummary, [{**cell_key, **combine_rows(month_rows)[0]}])))
    together(conn, steps)


def _old(state, key: str):  # noqa: ANN001, ANN202 - an InstanceState's value before this flush
    history = state.attrs[key].history
    for values in (history.deleted, history.unchanged, history.added):
        if values:
            return values[0]
    return None


TOUCHED = "moladis.summaries.touched"  # session.info key: {athlete_id: {day}} flushed, not yet recounted
# session.info key: {(athlete_id, day): [(throw row, counted flags), ...]} of the throws inserted,
# and None for a day something else happened to (an edit, a delete): those days are recounted.
INSERTED = "moladis.summaries.inserted"


def _throw_row(obj: Throw) -> tuple[tuple, tuple]:
    """A new throw's THROW_COLUMNS row and COUNTED's columns, as the database will return them."""
    def num(v):  # noqa: ANN001, ANN202
        return None if v is None else float(v)

    row = (obj.id, int(obj.captured_unix_ms), num(obj.implement_kg), num(obj.peak_speed_mps),
           num(obj.peak_speed_low_mps), num(obj.peak_speed_high_mps), obj.peak_speed_reconstructed, obj.accel_source)
    return row, (num(obj.peak_speed_mps), obj.simulated, obj.verification, obj.include_unverified)


def note_inserted(session: Session, obj: Throw) -> None:
    """Note a throw inserted in `session`'s transaction, as `_after_flush` notes one the ORM
    flushed: a writer that inserts with a Core statement (the upload, crud/throws.py) calls
    this, so the commit adds it to (or recounts) its cells all the same."""
    touched: dict[int, set[int]] = session.info.setdefault(TOUCHED, defaultdict(set))
    inserted: dict[tuple[int, int], list | None] = session.info.setdefault(INSERTED, {})
    day = day_of(obj.captured_unix_ms)
    touched[obj.athlete_id].add(day)
    if inserted.get((obj.athlete_id, day), []) is not None:
        inserted.setdefault((obj.athlete_id, day), []).append(_throw_row(obj))


@event.listens_for(Session, "after_flush")
def _after_flush(session: Session, _context) -> None:  # noqa: ANN001
    """Note the cells a flush touched; `_before_commit` recounts them. Recounting at commit, not
    at each flush, holds the athlete lock only for the recount itself (not for the throw's
    200 kB of data that follows), so concurrent uploads of one athlete queue for less."""
    touched: dict[int, set[int]] = session.info.setdefault(TOUCHED, defaultdict(set))
    inserted: dict[tuple[int, int], list | None] = session.info.setdefault(INSERTED, {})

    def other(athlete_id: int, day: int) -> None:
        touched[athlete_id].add(day)
        inserted[(athlete_id, day)] = None

    for obj in session.new:
        if isinstance(obj, Throw):
            note_inserted(session, obj)
    for obj in session.dirty:
        if isinstance(obj, Throw) and session.is_modified(obj, include_collections=False):
            state = inspect(obj)
            other(_old(state, "athlete_id"), day_of(_old(state, "captured_unix_ms")))
            other(obj.athlete_id, day_of(obj.captured_unix_ms))
    for obj in session.deleted:
        if isinstance(obj, Throw):
            state = inspect(obj)
            other(_old(state, "athlete_id"), day_of(_old(state, "captured_unix_ms")))


@event.listens_for(Session, "before_commit")
def _before_commit(session: Session) -> None:
    session.flush()  # what is still pending, so its cells are noted too
    touched = session.info.pop(TOUCHED, None)
    inserted = session.info.pop(INSERTED, None) or {}
    if touched:
        # one inserted throw and nothing else on its day: added without a recount
        added = {key: rows[0] for key, rows in inserted.items() if rows is not None and len(rows) == 1}
        refresh(session.connection(), touched, added)


@event.listens_for(Session, "after_rollback")
def _after_rollback(session: Session) -> None:
    session.info.pop(TOUCHED, None)  # those writes are gone, and so is the need to recount
    session.info.pop(INSERTED, None)


# --- rebuilding ------------------------------------------------------------------------------
def rebuild(conn: Connection, athlete_ids: Sequence[int] | None = None) -> int:
    """Recount every summary (or those of `athlete_ids`) from the throws, in the caller's
    transaction; returns the number of day cells written."""
    tables = (AthleteDaySummary, AthleteMonthSummary, AthleteSummary, AthleteDayTotal)
    if athlete_ids is None:
        ids = [r[0] for r in conn.execute(select(Athlete.id).order_by(Athlete.id)).all()]
        for table in tables:
            conn.execute(delete(table))
    else:
        ids = sorted(set(athlete_ids))
        for table in tables:
            conn.execute(delete(table).where(table.athlete_id.in_(ids)))
    _lock_athletes(conn, ids)
    written = 0
    for start in range(0, len(ids), 20):  # a few athletes per read: bounded memory
        chunk = ids[start:start + 20]
        by_athlete: dict[int, list] = defaultdict(list)
        stmt = select(Throw.athlete_id, *THROW_COLUMNS).where(Throw.athlete_id.in_(chunk), COUNTED)
        for r in conn.execute(stmt).all():
            by_athlete[r[0]].append(r[1:])
        day_rows, month_rows, all_rows, total_rows = [], [], [], []
        for athlete_id, rows in sorted(by_athlete.items()):
            cells = throw_cells(rows)
            total_rows += [{"athlete_id": athlete_id, "day": d, "implement_g": g, "measured_only": m, **t}
                           for (d, g, m), t in day_totals(cells).items()]
            per_pair: dict[tuple[int, str], list[tuple[int, dict]]] = defaultdict(list)
            for (d, g, s), c in cells.items():
                day_rows.append({"athlete_id": athlete_id, "day": d, "implement_g": g, "source": s, **c})
                per_pair[(g, s)].append((d, c))
            for (g, s), items in sorted(per_pair.items()):
                items.sort(key=lambda e: e[0])  # day order, as _recount reads them
                by_month: dict[int, list[dict]] = defaultdict(list)
                for d, c in items:
                    by_month[month_of_day(d)].append(c)
                months = [(m, combine(cells)) for m, cells in sorted(by_month.items())]
                month_rows += [{"athlete_id": athlete_id, "month": m, "implement_g": g, "source": s, **c}
                               for m, c in months]
                all_rows.append({"athlete_id": athlete_id, "implement_g": g, "source": s,
                                 **combine([c for _, c in months])})
        insert_cells(conn, AthleteDaySummary, day_rows)
        insert_cells(conn, AthleteMonthSummary, month_rows)
        insert_cells(conn, AthleteSummary, all_rows)
        insert_total_rows(conn, total_rows)
        written += len(day_rows)
    return written


def read_all(conn: Connection) -> tuple[list[dict], list[dict], list[dict], list[dict]]:
    """Every summary row as plain dicts, in key order: day, month and all-time cells and the
    per-day totals (what the consistency tests compare)."""
    out = []
    for table, keys in ((AthleteDaySummary, DAY_KEY), (AthleteMonthSummary, MONTH_KEY), (AthleteSummary, ALL_KEY),
                        (AthleteDayTotal, TOTAL_KEY)):
        rows = conn.execute(select(table).order_by(*(getattr(table, k) for k in keys))).mappings().all()
        out.append([dict(r) for r in rows])
    return tuple(out)


# --- maintenance command ---------------------------------------------------------------------
def register(subparsers: argparse._SubParsersAction) -> None:
    summaries = subparsers.add_parser("summaries", help="per-athlete summaries behind trends and boards")
    sub = summaries.add_subparsers(dest="summaries_command", required=True)
    cmd = sub.add_parser("rebuild", help="recount every summary from the throws (after a bulk load, or a "
                                         "change of which throws count)")
    cmd.set_defaults(func=cmd_rebuild)


def cmd_rebuild(_args: argparse.Namespace) -> int:
    from moladis.app.core.config import get_settings
    from moladis.app.core.db import make_engine

    engine = make_engine(get_settings().database_url)
    try:
        with engine.begin() as conn:
            cells = rebuild(conn)
    finally:
        engine.dispose()
    print(f"summaries rebuilt: {cells} day cells")
    return 0

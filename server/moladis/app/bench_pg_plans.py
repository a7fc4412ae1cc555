"""A trend's three reads on PostgreSQL under a generic and under a custom plan (issue 25 round 13).

    .venv/bin/python -m moladis.app.bench_pg_plans [--throws-per-athlete 1000 10000] [--rounds 2]

psycopg prepares a statement on its 5th run; PostgreSQL then may plan it once for every value
of its parameters (plan_cache_mode auto, the default) or plan each run for its values
(force_custom_plan, what core/db.py now asks for). For each size: a test cluster filled as
bench.py does (bench.populate, bench.steady_state), then the statements `athlete_trends` sends
for the bench's filtered trend (Mar-Sep, 1 kg) and for the unfiltered one, 200 athletes drawn
at random, timed per statement (wall ms, client included) under each mode, the modes taking
turns `--rounds` times in the same run: only the ratio between the modes compares.
"""

from __future__ import annotations

import argparse
import datetime as dt
import sys
import time

import numpy as np

MODES = ("auto", "force_custom_plan")
FILTERED = dict(date_from=dt.date(2026, 3, 1), date_to=dt.date(2026, 9, 30), implement_kg=1.0, measured_only=False)
UNFILTERED = dict(date_from=None, date_to=None, implement_kg=None, measured_only=False)


def trend_statements(filters: dict) -> dict[str, object]:
    """The three reads `athlete_trends` sends under `filters` (rolling_n 10), by name."""
    from moladis.app.crud.stats import (BEST_CELL_COLUMNS, TREND_THROWS, _cells_statement, _latest_statement,
                                        _per_day_statement)

    return {"latest throws": _latest_statement(TREND_THROWS + 9, **filters),
            "per-day line": _per_day_statement(**filters),
            "cells": _cells_statement(BEST_CELL_COLUMNS, "athlete", **filters)}


def _statements() -> dict[str, object]:
    return {f"{case}: {name}": st for case, f in (("trend, filtered", FILTERED), ("trend", UNFILTERED))
            for name, st in trend_statements(f).items()}


def _time_mode(url: str, mode: str, athletes: np.ndarray, statements: dict) -> dict[str, list[float]]:
    from sqlalchemy import create_engine

    engine = create_engine(url, connect_args={"options": f"-c plan_cache_mode={mode}"})
    times: dict[str, list[float]] = {name: [] for name in statements}
    try:
        with engine.connect() as conn:
            for a in athletes:
                for name, prebuilt in statements.items():
                    t0 = time.perf_counter()
                    prebuilt.raw(conn, athlete_id=int(a))
                    times[name].append((time.perf_counter() - t0) * 1e3)
    finally:
        engine.dispose()
    return times


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--throws-per-athlete", type=int, nargs="+", default=[1000, 10000])
    parser.add_argument("--rounds", type=int, default=2)
    args = parser.parse_args(argv)
    from moladis.app import bench, pgcluster
    from moladis.app.core.db import make_engine

    statements = _statements()
    print("| throws per athlete | statement | p50 ms, auto | p50 ms, force_custom_plan | ratio | p95 auto | p95 custom |")
    print("|---:|---|---:|---:|---:|---:|---:|")
    for size in args.throws_per_athlete:
        cluster = pgcluster.start_cluster()
        try:
            bench.run_migrations(cluster.url)
            _, _, athletes, _ = bench.populate(cluster.url, size)
            engine = make_engine(cluster.url)
            bench.steady_state(engine)
            engine.dispose()
            pick = np.random.default_rng(7).choice(athletes, 200)
            merged: dict[str, dict[str, list[float]]] = {m: {n: [] for n in statements} for m in MODES}
            for _ in range(args.rounds):
                for mode in MODES:
                    for name, t in _time_mode(cluster.url, mode, pick, statements).items():
                        merged[mode][name] += t
            for name in statements:
                a, c = (np.asarray(merged[m][name]) for m in MODES)
                print(f"| {size:,} | {name} | {np.median(a):.2f} | {np.median(c):.2f} | {np.median(c) / np.median(a):.2f} "
                      f"| {np.percentile(a, 95):.2f} | {np.percentile(c, 95):.2f} |")
        finally:
            cluster.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())

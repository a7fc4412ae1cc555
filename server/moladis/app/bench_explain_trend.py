"""PostgreSQL's own account of a filtered trend's three reads, on the bench's data (issue 25 round 13).

    .venv/bin/python -m moladis.app.bench_explain_trend [--throws-per-athlete 10000]

Starts a test cluster (pgcluster), fills it as bench.py does (bench.populate, then
bench.steady_state), and prints EXPLAIN (ANALYZE, BUFFERS) of the statements `athlete_trends`
sends for the bench's "trend, filtered" case (Mar-Sep, 1 kg): the latest throws, the per-day
line and the month/day cells, each run twice so the second plan is the cached one. Says whether
a read's time on the server grows with the history (rows scanned, buffers) or stays at its caps.
"""

from __future__ import annotations

import argparse
import sys

def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--throws-per-athlete", type=int, default=10000)
    args = parser.parse_args(argv)
    from moladis.app import bench, pgcluster
    from moladis.app.bench_pg_plans import FILTERED, trend_statements
    from moladis.app.core.db import make_engine

    cluster = pgcluster.start_cluster()
    try:
        bench.run_migrations(cluster.url)
        _, _, athletes, _ = bench.populate(cluster.url, args.throws_per_athlete)
        engine = make_engine(cluster.url)
        bench.steady_state(engine)
        statements = trend_statements(FILTERED)
        athlete = int(athletes[3])
        with engine.connect() as conn:
            for name, prebuilt in statements.items():
                sql = str(prebuilt.statement.compile(dialect=engine.dialect, compile_kwargs={"literal_binds": True}))
                # literal_binds renders the unbound athlete parameter as NULL: put the athlete in.
                sql = sql.replace("athlete_id = NULL", f"athlete_id = {athlete}")
                for _ in range(2):
                    plan = [r[0] for r in conn.exec_driver_sql("EXPLAIN (ANALYZE, BUFFERS) " + sql)]
                print(f"== {name} (athlete {athlete}, {args.throws_per_athlete:,} throws per athlete)")
                print("\n".join(plan))
        engine.dispose()
    finally:
        cluster.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())

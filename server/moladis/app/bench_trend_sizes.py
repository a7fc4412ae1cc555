"""How long a trend's lists are at N throws per athlete, on the bench's data (issue 25 round 8).

    .venv/bin/python -m moladis.app.bench_trend_sizes 1000 10000

The bench's flatness check compares a case's p95 at two sizes. A trend lists at most
TREND_THROWS throws and one row per day, so its answer stops growing once a filter holds that
many throws and a throw on every day of its range. This prints, for the first 10 athletes of a
fresh SQLite database filled by bench.populate, the lengths of `per_throw` and `per_day` of the
unfiltered and of the bench's filtered trend (Mar-Sep, 1 kg): whether a size is below the caps.
"""

from __future__ import annotations

import datetime as dt
import sys
import tempfile
from pathlib import Path

FILTERS = {"trend": {}, "trend, filtered": dict(date_from=dt.date(2026, 3, 1), date_to=dt.date(2026, 9, 30),
                                                implement_kg=1.0)}


def main(argv: list[str] | None = None) -> int:
    from sqlalchemy import select

    from moladis.app import bench
    from moladis.app.core.db import make_engine, make_sessionmaker, run_migrations
    from moladis.app.crud.stats import athlete_trends
    from moladis.app.models import Athlete

    sizes = [int(a) for a in (argv if argv is not None else sys.argv[1:])] or [1000, 10000]
    print("| throws per athlete | case | per_throw lengths | per_day min-max |\n|---:|---|---|---|")
    for n in sizes:
        with tempfile.TemporaryDirectory() as tmp:
            url = f"sqlite:///{Path(tmp) / 'sizes.db'}"
            run_migrations(url)
            bench.populate(url, n)
            engine = make_engine(url)
            with make_sessionmaker(engine)() as db:
                athletes = db.scalars(select(Athlete).order_by(Athlete.id)).all()[:10]
                for case, filters in FILTERS.items():
                    out = [athlete_trends(db, athlete=a, rolling_n=10, **filters) for a in athletes]
                    throws = sorted({len(o["per_throw"]) for o in out})
                    days = [len(o["per_day"]) for o in out]
                    print(f"| {n:,} | {case} | {min(throws)}-{max(throws)} | {min(days)}-{max(days)} |")
            engine.dispose()
    return 0


if __name__ == "__main__":
    sys.exit(main())

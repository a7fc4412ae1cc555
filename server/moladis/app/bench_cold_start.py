"""A cold server's start-up and its first uploads, wall time (issue 25 round 8: compiled kernels).

    .venv/bin/python -m moladis.app.bench_cold_start [--no-warm-up]
    # a tree without the kernels (run by path, from outside the tree's server/)
    PYTHONPATH=<tree>/server .venv/bin/python server/moladis/app/bench_cold_start.py

Run it as a fresh process (that is the point: nothing imported or compiled yet). It times the
import of the app, the app's lifespan start (where fit_kernels.warm_up loads the constrained
fit's compiled kernels from numba's cache, or compiles them on a machine's first run), then
the first three uploads of the bench's captures on a throwaway SQLite database. With
--no-warm-up the lifespan skips the warm-up, so the first upload pays what it would have.
"""

from __future__ import annotations

import argparse
import base64
import importlib.util
import sys
import tempfile
import time
import uuid
from pathlib import Path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--no-warm-up", action="store_true")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    from moladis.app import bench
    from moladis.app.main import create_app

    imported_s = time.perf_counter() - t0
    kernels = "no" if args.no_warm_up else "yes"
    if importlib.util.find_spec("moladis.kinematics.fit_kernels") is None:
        kernels = "(no kernels in this tree)"
    if args.no_warm_up:
        from moladis.kinematics import fit_kernels

        fit_kernels.warm_up = lambda: None
    logs = bench.simulated_logs(3)
    with tempfile.TemporaryDirectory(prefix="moladis-cold-") as tmp:
        url = f"sqlite:///{tmp}/cold.db"
        bench.run_migrations(url)
        coach_id, _, athlete_ids, _ = bench.populate(url, 1)
        settings = bench.Settings(database_url=url, secret_key=bench.SECRET, web_dist=Path("/nonexistent"))
        app = create_app(settings, serve_web=False)
        engine = bench.make_engine(url)
        with bench.make_sessionmaker(engine)() as db:
            token = bench.issue_token(db, user=db.get(bench.User, coach_id), secret_key=bench.SECRET,
                                      expire_minutes=60)
        engine.dispose()
        headers = {"Authorization": "Bearer " + token}
        client = bench.InProcessClient(app)
        t0 = time.perf_counter()
        with client:
            started_s = time.perf_counter() - t0
            uploads_ms = []
            for i, log in enumerate(logs):
                body = dict(id=str(uuid.UUID(int=i + 1, version=4)), athlete_id=int(athlete_ids[0]), implement_kg=2.0,
                            capture_log_b64=base64.b64encode(log).decode())
                t0 = time.perf_counter()
                res = client.request("POST", "/api/throws", headers=headers, json=body)
                uploads_ms.append((time.perf_counter() - t0) * 1000)
                if res.status_code != 201:
                    print(f"upload {i + 1}: expected 201, got {res.status_code} {res.text}", file=sys.stderr)
                    return 1
        app.state.engine.dispose()
    print(f"| warm-up at start | import of the app s | lifespan start s | upload 1 ms | upload 2 ms | upload 3 ms |\n"
          f"|---|---:|---:|---:|---:|---:|\n"
          f"| {kernels} | {imported_s:.2f} | {started_s:.2f} | "
          + " | ".join(f"{ms:.1f}" for ms in uploads_ms) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())

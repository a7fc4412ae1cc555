"""Where a request's CPU goes, function by function: the bench's cases under cProfile, in ONE thread.

    .venv/bin/python -m moladis.app.bench_cprofile [--throws-per-athlete 1000] [--backend sqlite]
        [--db PATH] [--n 40] [--top 25] [--case trend ...]

cProfile sees only the thread it runs in, and under TestClient the app runs on an event-loop
thread with sync routes and dependencies in a thread pool. Here the app is driven by
httpx.AsyncClient over ASGITransport on this thread's event loop, and `anyio.to_thread.run_sync`
(what Starlette and FastAPI use for sync code) runs its function inline, so every call of a
request is in one profile. The thread-pool hop itself is not measured (it costs the same on
every route). Prints, per case, the process CPU ms per request (time.process_time, without the
profiler) and the top functions by own time and by cumulative time (with the profiler).
"""

from __future__ import annotations

import argparse
import asyncio
import base64
import cProfile
import gc
import io
import pstats
import sys
import tempfile
import time
import uuid
from pathlib import Path


def _inline_threads() -> None:
    import anyio.to_thread

    async def run_sync(func, *args, abandon_on_cancel=False, cancellable=None, limiter=None):  # noqa: ANN001, ANN202, ARG001
        return func(*args)

    anyio.to_thread.run_sync = run_sync


CASES = ("baseline", "trend", "trend, filtered", "squad comparison", "squad comparison, date range",
         "squad figure JSON", "trend figure JSON", "upload + processing",
         "squad of 50")  # last: it moves every athlete into one squad


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--throws-per-athlete", type=int, default=1000)
    parser.add_argument("--backend", choices=["sqlite", "postgresql"], default="sqlite")
    parser.add_argument("--db", type=Path, help="a SQLite file bench.populate already filled (reused; else a "
                                                  "fresh database is made)")
    parser.add_argument("--n", type=int, default=40, help="requests per case")
    parser.add_argument("--top", type=int, default=20)
    parser.add_argument("--case", nargs="+", choices=CASES, default=list(CASES))
    parser.add_argument("--callers", help="also print who calls the functions matching this regex (pstats)")
    args = parser.parse_args(argv)
    _inline_threads()
    import httpx
    from sqlalchemy import select

    from moladis.app import bench
    from moladis.app.core.config import Settings
    from moladis.app.core.db import make_engine, make_sessionmaker, run_migrations
    from moladis.app.crud.logins import issue_token
    from moladis.app.main import create_app
    from moladis.app.models import Athlete, Squad, User

    cluster, tmp = None, tempfile.TemporaryDirectory()
    try:
        if args.backend == "postgresql":
            from moladis.app import pgcluster

            cluster = pgcluster.start_cluster()
            url = cluster.url
        else:
            path = args.db or Path(tmp.name) / "profile.db"
            url = f"sqlite:///{path}"
        fresh = args.db is None or not args.db.exists()
        run_migrations(url)
        if fresh:
            bench.populate(url, args.throws_per_athlete)
        engine = make_engine(url)
        with make_sessionmaker(engine)() as db:
            coach = db.scalars(select(User).where(User.email == "bench@example.org")).one()
            squads = db.scalars(select(Squad.id).where(Squad.coach_id == coach.id).order_by(Squad.id)).all()
            big_id = squads[-1]
            squad_ids = squads[:-1]
            athlete_ids = db.scalars(select(Athlete.id).order_by(Athlete.id)).all()
            token = issue_token(db, user=coach, secret_key=bench.SECRET, expire_minutes=600)
        engine.dispose()
        app = create_app(Settings(database_url=url, secret_key=bench.SECRET, web_dist=Path("/nonexistent")),
                         serve_web=False)
        headers = {"Authorization": "Bearer " + token, "Accept-Encoding": "gzip"}
        logs = bench.simulated_logs(min(args.n, 12) + 3) if "upload + processing" in args.case else []
        a = lambda i: athlete_ids[i % len(athlete_ids)]  # noqa: E731
        s = lambda i: squad_ids[i % len(squad_ids)]  # noqa: E731
        make = {
            "baseline": lambda i: ("GET", f"/api/squads/{s(i)}", None),
            "trend": lambda i: ("GET", f"/api/athletes/{a(i)}/trends", None),
            "trend, filtered": lambda i: ("GET", f"/api/athletes/{a(i)}/trends?date_from=2026-03-01&date_to=2026-09-30"
                                                 "&implement_kg=1", None),
            "squad comparison": lambda i: ("GET", f"/api/squads/{s(i)}/comparison", None),
            "squad comparison, date range": lambda i: ("GET", f"/api/squads/{s(i)}/comparison?date_from=2026-03-01"
                                                              "&date_to=2026-09-30", None),
            "squad of 50": lambda i: ("GET", f"/api/squads/{big_id}/comparison", None),
            "squad figure JSON": lambda i: ("GET", f"/api/squads/{s(i)}/figures/comparison", None),
            "trend figure JSON": lambda i: ("GET", f"/api/athletes/{a(i)}/figures/trend", None),
            "upload + processing": lambda i: ("POST", "/api/throws", dict(
                id=str(uuid.uuid4()), athlete_id=int(athlete_ids[0]), implement_kg=2.0,
                capture_log_b64=base64.b64encode(logs[i % len(logs)]).decode())),
        }

        async def run() -> None:
            gc.collect()
            gc.freeze()  # as the app's lifespan does
            transport = httpx.ASGITransport(app=app)
            async with httpx.AsyncClient(transport=transport, base_url="http://bench") as client:
                for case in args.case:
                    if case == "squad of 50":
                        with make_sessionmaker(app.state.engine)() as db:
                            db.query(Athlete).update({Athlete.squad_id: big_id})
                            db.commit()

                    async def go(i: int) -> None:
                        m, u, body = make[case](i)
                        # read raw, as bench.InProcessClient does: the client's gzip decoding is not the server's
                        async with client.stream(m, u, headers=headers, json=body) as res:
                            raw = b"".join([chunk async for chunk in res.aiter_raw()])
                        if res.status_code not in (200, 201):
                            raise RuntimeError(f"{m} {u}: {res.status_code} {raw[:200]!r}")

                    for i in range(3):
                        await go(i)
                    cpu = []
                    for i in range(args.n):
                        c0 = time.process_time()
                        await go(i)
                        cpu.append((time.process_time() - c0) * 1000)
                    cpu.sort()
                    prof = cProfile.Profile()
                    prof.enable()
                    for i in range(args.n):
                        await go(i)
                    prof.disable()
                    out = io.StringIO()
                    stats = pstats.Stats(prof, stream=out)
                    stats.sort_stats("tottime").print_stats(args.top)
                    # cumulative: the app's own functions and the middleware (where the time is spent below)
                    stats.sort_stats("cumulative").print_stats(r"moladis/app|gzip\.py|solve_dependencies|"
                                                               r"serialize_response|_match", args.top)
                    if args.callers:
                        stats.print_callers(args.callers)
                    print(f"=== {case}: CPU p50 {cpu[len(cpu) // 2]:.2f} ms, p95 {cpu[int(0.95 * (len(cpu) - 1))]:.2f} "
                          f"ms per request (n={args.n}, without the profiler)")
                    print("\n".join(line for line in out.getvalue().splitlines() if line.strip()
                                    and not line.startswith(("   Ordered", "   List reduced"))))

        asyncio.run(run())
        app.state.engine.dispose()
    finally:
        if cluster is not None:
            cluster.stop()
        tmp.cleanup()
    return 0


if __name__ == "__main__":
    sys.exit(main())

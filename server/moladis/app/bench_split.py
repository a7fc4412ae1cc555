"""Where a request's CPU goes, without a profiler: thread and phase CPU of the bench's cases.

    .venv/bin/python -m moladis.app.bench_split [--db URL] [--throws-per-athlete 1000]
        [--backend sqlite|postgresql] [--n 60] [--uploads 12]

For each read case: wall and process CPU per request (as bench.py measures them), the CPU of
the thread-pool jobs (the sync dependencies and the route: authentication, access check,
queries, statistics), the rest (the event loop's thread: the ASGI middleware, routing,
dependency solving, JSON response, gzip, and the bench's client), and the client's own CPU
(bench.Replay). For uploads, the CPU of each phase inside the route's job (thread CPU of the
named functions). cProfile's overhead is large for code made of many small calls, so its
shares misstate the framework's; these are time.thread_time() figures (issue 25 round 4).
Compare two trees by running this with PYTHONPATH=<git archive of the other>/server beside
this one, at the same time, on the same database: both then see the same machine load.
"""

from __future__ import annotations

import argparse
import base64
import collections
import datetime as dt
import sys
import tempfile
import time
import uuid
from pathlib import Path

import numpy as np

UPLOAD_PHASES = (  # (module, function, label): timed inside the route's job
    ("moladis.app.crud.throws", "decode_and_process", "decode + pipeline"),
    ("moladis.app.crud.throws", "_existing", "id check"),
    ("moladis.app.crud.throws", "upsert_capture_device", "device upsert"),
    ("moladis.app.crud.throws", "build_throw_rows", "build rows"),
    ("moladis.app.crud.summaries", "refresh", "summaries recount"),
    ("moladis.app.crud.summaries", "_add_throw", "summaries: the add's reads and writes (inside the recount)"),
    ("moladis.app.crud.throws", "store_throw", "store_throw (all of the write)"),
    ("moladis.app.crud.throws", "create_throw", "create_throw (the route's crud call)"),
    # issue 25 round 8: the parts around the crud call and inside the write (absent on older trees: "-")
    ("moladis.app.crud.throws", "decode_b64", "base64 decode"),
    ("moladis.app.crud.throws", "_insert_rows", "INSERT of the throw and its data"),
    ("sqlalchemy.orm.Session", "commit", "Session.commit (every one: the summaries' upkeep, COMMIT)"),
    ("starlette.requests.Request", "json", "JSON parse of the request body (event loop)"),
    ("fastapi.dependencies.utils", "request_body_to_args", "body validation into ThrowCreate (event loop)"),
    ("moladis.app.api.deps", "authenticate", "authentication (its own job)"),
)


def _count_thread_jobs(jobs: list[float]):  # noqa: ANN202 - returns the undo
    """Every anyio thread-pool job (how Starlette and FastAPI run sync code) adds its thread CPU."""
    import anyio.to_thread

    original = anyio.to_thread.run_sync

    async def run_sync(func, *args, **kw):  # noqa: ANN001, ANN002, ANN003, ANN202
        def timed(*a):  # noqa: ANN002, ANN202
            c0 = time.thread_time()
            try:
                return func(*a)
            finally:
                jobs[0] += time.thread_time() - c0

        return await original(timed, *args, **kw)

    anyio.to_thread.run_sync = run_sync
    return lambda: setattr(anyio.to_thread, "run_sync", original)


def _time_phases(phases: dict[str, float]):  # noqa: ANN202 - returns the undo
    import importlib

    import inspect

    originals = []
    for module_name, name, label in UPLOAD_PHASES:
        try:
            module = importlib.import_module(module_name)
        except ImportError:  # a class: module.Class
            parent, _, attr = module_name.rpartition(".")
            module = getattr(importlib.import_module(parent), attr)
        func = getattr(module, name, None)
        if func is None:  # not in this tree
            phases[label] = phases[WALL + label] = np.nan
            continue

        # The wall time beside the CPU (issue 25 round 11): on PostgreSQL the difference is the
        # waits on the server (its own work and the round trips), which thread CPU cannot see.
        if inspect.iscoroutinefunction(func):  # on the event loop: its thread's CPU while it runs
            async def timed(*a, _func=func, _label=label, **k):  # noqa: ANN002, ANN003, ANN202
                c0, t0 = time.thread_time(), time.perf_counter()
                try:
                    return await _func(*a, **k)
                finally:
                    phases[_label] += time.thread_time() - c0
                    phases[WALL + _label] += time.perf_counter() - t0
        else:
            def timed(*a, _func=func, _label=label, **k):  # noqa: ANN002, ANN003, ANN202
                c0, t0 = time.thread_time(), time.perf_counter()
                try:
                    return _func(*a, **k)
                finally:
                    phases[_label] += time.thread_time() - c0
                    phases[WALL + _label] += time.perf_counter() - t0

        originals.append((module, name, func))
        setattr(module, name, timed)
    return lambda: [setattr(module, name, func) for module, name, func in reversed(originals)]


def _time_gc(phases: dict[str, float]):  # noqa: ANN202 - returns the undo
    """The cyclic collector's CPU, whichever thread it interrupts (gc.callbacks: start and stop
    of every collection), as the phase "cyclic GC (any thread)"."""
    import gc

    started: list[float] = []

    def callback(phase: str, _info: dict) -> None:
        if phase == "start":
            started.append(time.thread_time())
        elif started:
            phases[GC_PHASE] += time.thread_time() - started.pop()

    gc.callbacks.append(callback)
    return lambda: gc.callbacks.remove(callback)


WALL = "wall: "  # the key prefix of a phase's wall time
GC_PHASE = "cyclic GC (any thread, inside the others or not)"


def _gzip_costs(answer: bytes, repeats: int = 50) -> None:
    """CPU ms and size of a trend's answer gzipped by zlib level 1 (Starlette's compressor, the
    app's before issue 25 round 4) and by ISA-L level 1 (the app's now)."""
    import zlib

    from isal import isal_zlib

    plain = zlib.decompress(answer, 47) if answer[:2] == b"\x1f\x8b" else answer
    for name, module in (("zlib level 1", zlib), ("ISA-L level 1", isal_zlib)):
        c0 = time.process_time()
        for _ in range(repeats):
            packer = module.compressobj(1, module.DEFLATED, 31)
            packed = packer.compress(plain) + packer.flush()
        assert zlib.decompress(packed, 47) == plain
        print(f"| gzip of the trend's {len(plain):,} B answer, {name} | {(time.process_time() - c0) / repeats * 1000:.2f} "
              f"ms CPU, {len(packed):,} B |")


def _ms(total_s: float, n: int) -> str:
    return "-" if np.isnan(total_s) else f"{total_s / n * 1000:.2f}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--db", help="a database bench.populate filled (else a fresh SQLite or PostgreSQL one)")
    parser.add_argument("--backend", choices=["sqlite", "postgresql"], default="sqlite")
    parser.add_argument("--throws-per-athlete", type=int, default=1000)
    parser.add_argument("--n", type=int, default=60, help="requests per read case")
    parser.add_argument("--uploads", type=int, default=12)
    parser.add_argument("--athlete-index", type=int, default=0, help="whose uploads (two trees at once: differ)")
    parser.add_argument("--earlier", action="store_true",
                        help="uploads captured inside the history (15 Jun 2026 from 00:00, 90 s apart), before "
                             "their day's later throws: each day recounted, not added (bench.UPLOADS_START_MS)")
    args = parser.parse_args(argv)
    jobs = [0.0]
    phases: dict[str, float] = collections.defaultdict(float)
    undo = [_count_thread_jobs(jobs), _time_phases(phases), _time_gc(phases)]
    try:
        return _run(args, jobs, phases)
    finally:
        for step in undo:
            step()


def _run(args: argparse.Namespace, jobs: list[float], phases: dict[str, float]) -> int:
    from sqlalchemy import select

    from moladis.app import bench
    from moladis.app.core.config import Settings
    from moladis.app.core.db import make_engine, make_sessionmaker, run_migrations
    from moladis.app.crud.logins import issue_token
    from moladis.app.main import create_app
    from moladis.app.models import Athlete, Squad, User

    cluster, tmp = None, tempfile.TemporaryDirectory()
    try:
        url = args.db
        if url is None:
            if args.backend == "postgresql":
                from moladis.app import pgcluster

                cluster = pgcluster.start_cluster()
                url = cluster.url
            else:
                url = f"sqlite:///{Path(tmp.name) / 'split.db'}"
            run_migrations(url)
            bench.populate(url, args.throws_per_athlete)
        engine = make_engine(url)
        with make_sessionmaker(engine)() as db:
            coach = db.scalars(select(User).where(User.email == "bench@example.org")).one()
            squads = db.scalars(select(Squad.id).where(Squad.coach_id == coach.id).order_by(Squad.id)).all()[:-1]
            athletes = db.scalars(select(Athlete.id).order_by(Athlete.id)).all()
            token = issue_token(db, user=coach, secret_key=bench.SECRET, expire_minutes=600)
        engine.dispose()
        app = create_app(Settings(database_url=url, secret_key=bench.SECRET, web_dist=Path("/nonexistent")),
                         serve_web=False)
        headers = {"Authorization": "Bearer " + token, "Accept-Encoding": "gzip"}
        reads = {
            "baseline: read one squad": lambda i: f"/api/squads/{squads[i % len(squads)]}",
            "trend": lambda i: f"/api/athletes/{athletes[i % len(athletes)]}/trends",
            "trend, filtered": lambda i: f"/api/athletes/{athletes[i % len(athletes)]}/trends?date_from=2026-03-01"
                                         "&date_to=2026-09-30&implement_kg=1",
            "squad comparison": lambda i: f"/api/squads/{squads[i % len(squads)]}/comparison",
            "squad figure JSON": lambda i: f"/api/squads/{squads[i % len(squads)]}/figures/comparison",
            "trend figure JSON": lambda i: f"/api/athletes/{athletes[i % len(athletes)]}/figures/trend",
        }
        earlier_ms = int(dt.datetime(2026, 6, 15, tzinfo=dt.UTC).timestamp() * 1000)
        logs = bench.simulated_logs(args.uploads + 3, *([earlier_ms] if args.earlier else []))
        rng = np.random.default_rng(time.time_ns())
        bodies = [dict(id=str(uuid.UUID(bytes=rng.bytes(16), version=4)), athlete_id=int(athletes[args.athlete_index]),
                       implement_kg=2.0, capture_log_b64=base64.b64encode(log).decode()) for log in logs]
        print("| case | wall p50 | CPU p50 | thread-pool jobs CPU p50 | event-loop thread CPU p50 | client CPU p50 |")
        print("|---|---:|---:|---:|---:|---:|")
        with bench.InProcessClient(app) as client:
            bench._timed(client, "GET", reads["trend"], headers, 10)  # warm-up
            cases = [(case, "GET", url_of, None, args.n) for case, url_of in reads.items()]
            cases.append(("upload + processing", "POST", lambda i: "/api/throws", lambda i: bodies[i + 3], args.uploads))
            for i in range(3):
                client.request("POST", "/api/throws", headers=headers, json=bodies[i])  # warm-up
            for case, method, url_of, body_of, n in cases:
                wall, cpu, job, answers = [], [], [], []
                for label in phases:
                    phases[label] *= 0  # keeps "not in this tree" (nan)
                for i in range(n):
                    body = body_of(i) if body_of else None
                    j0, c0, t0 = jobs[0], time.process_time(), time.perf_counter()
                    res = client.request(method, url_of(i), headers=headers, json=body)
                    wall.append((time.perf_counter() - t0) * 1000)
                    cpu.append((time.process_time() - c0) * 1000)
                    job.append((jobs[0] - j0) * 1000)
                    if res.status_code not in (200, 201):
                        raise RuntimeError(f"{method} {url_of(i)}: {res.status_code} {res.text}")
                    answers.append((url_of(i), body, res))
                replay = getattr(client, "client_cpu_ms", None)  # absent on a tree before issue 25 round 4
                own = [replay(method, u, headers=headers, json=b, answer=r) for u, b, r in answers] if replay else [np.nan]
                loop = np.subtract(cpu, job)
                print(f"| {case} | {np.median(wall):.1f} | {np.median(cpu):.1f} | {np.median(job):.1f} | "
                      f"{np.median(loop):.1f} | {np.median(own):.1f} |")
                if case == "trend":
                    _gzip_costs(answers[-1][2].content)
                if method == "POST":
                    print("\nupload phases, thread CPU and wall per upload (mean; nested: the last two hold the "
                          "others; wall minus CPU is waiting: the database, the GIL, the scheduler)\n")
                    print("| phase | CPU ms | wall ms |\n|---|---:|---:|")
                    for label in (*(label for _, _, label in UPLOAD_PHASES), GC_PHASE):
                        wall = np.nan if label == GC_PHASE else phases[WALL + label]  # a phase not run: 0
                        print(f"| {label} | {_ms(phases[label], n)} | {_ms(wall, n)} |")
        app.state.engine.dispose()
    finally:
        if cluster is not None:
            cluster.stop()
        tmp.cleanup()
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Where a request's time goes: a sampling profile of the bench's read and upload paths, by component.

    .venv/bin/python server/moladis/app/bench_profile.py [--throws-per-athlete 1000] [--backend sqlite]

Run as a file (not -m) so it also profiles an older tree: `PYTHONPATH=<old tree>/server python
<this file>` measures that tree's code with the same cases (issue 25 compares main 8b03058 with
this branch). Prints, per case, the mean wall time with and without `Accept-Encoding: gzip`, and
the busy time split into components (gzip, JSON encoding, pydantic, SQLAlchemy with its driver,
plotly, numpy, the kinematics pipeline, the rest).

A sampler, not cProfile: the app runs on TestClient's event-loop thread and sync routes in a
worker thread, and cProfile sees only the thread that starts it. Every 0.5 ms the sampler reads
every thread's innermost frame (sys._current_frames), skips threads that wait, and charges the
sample to the component of the innermost frame that belongs to one (C code such as zlib or the
JSON encoder is charged to its Python caller).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import threading
import time
from pathlib import Path

# Run as a file, Python puts this directory first on sys.path, where `alembic/` (the migrations)
# would hide the alembic package.
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]

COMPONENTS = (  # a frame's file path -> its component; the innermost frame that has one wins
    ("gzip", ("/gzip.py",)),
    ("json encode", ("json/encoder.py", "json/__init__.py", "fastapi/encoders.py")),
    ("pydantic", ("/pydantic",)),
    ("plotly", ("/plotly/", "_plotly_utils")),
    ("kinematics", ("moladis/kinematics",)),
    ("frames codec", ("moladis/frames",)),
    ("sqlalchemy+driver", ("/sqlalchemy/", "/psycopg/", "sqlite3")),
    ("numpy", ("/numpy/",)),
    ("moladis app", ("moladis/app",)),
    ("http client (TestClient)", ("/httpx/", "starlette/testclient", "/h11/")),
    ("starlette/fastapi/anyio", ("/starlette/", "/fastapi/", "/anyio/")),
)
WAITING = ("threading.py", "queue.py", "selectors.py", "concurrent/futures", "asyncio/base_events.py",
           "asyncio/events.py")


def _component(frame) -> str | None:  # noqa: ANN001
    innermost = frame.f_code.co_filename
    if any(w in innermost for w in WAITING) and frame.f_code.co_name in ("wait", "get", "select", "_worker",
                                                                          "_run_once", "acquire", "result"):
        return None  # a thread waiting for work: not busy
    while frame is not None:
        path = frame.f_code.co_filename
        for name, keys in COMPONENTS:
            if any(k in path for k in keys):
                return name
        frame = frame.f_back
    return "other"


class Sampler:
    """Samples of every busy thread's component, every `period_s`."""

    def __init__(self, period_s: float = 0.0005) -> None:
        self.period_s, self.counts, self.samples = period_s, {}, 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self) -> None:
        me = threading.get_ident()
        while not self._stop.is_set():
            self.samples += 1
            for ident, frame in sys._current_frames().items():
                if ident != me:
                    name = _component(frame)
                    if name is not None:
                        self.counts[name] = self.counts.get(name, 0) + 1
            time.sleep(self.period_s)

    def __enter__(self) -> Sampler:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--throws-per-athlete", type=int, default=1000)
    parser.add_argument("--backend", choices=["sqlite", "postgresql"], default="sqlite")
    parser.add_argument("--n", type=int, default=40, help="requests per case")
    args = parser.parse_args(argv)

    from fastapi.testclient import TestClient

    from moladis.app import bench
    from moladis.app.core.config import Settings
    from moladis.app.core.db import make_engine, make_sessionmaker, run_migrations
    from moladis.app.core.security import create_access_token
    from moladis.app.main import create_app
    from moladis.app.models import User

    cluster = None
    tmp = tempfile.TemporaryDirectory()
    if args.backend == "sqlite":
        url = f"sqlite:///{tmp.name}/profile.db"
    else:
        from moladis.app import pgcluster

        cluster = pgcluster.start_cluster()
        url = cluster.url
    try:
        run_migrations(url)
        kw = {"throws_per_athlete": args.throws_per_athlete} if "throws_per_athlete" in bench.populate.__code__.co_varnames else {}
        coach_id, squad_ids, athlete_ids, _big = bench.populate(url, **kw)
        app = create_app(Settings(database_url=url, secret_key=bench.SECRET, web_dist=Path("/nonexistent")),
                         serve_web=False)
        engine = make_engine(url)
        with make_sessionmaker(engine)() as db:
            key = db.get(User, coach_id).token_key
        engine.dispose()
        auth = {"Authorization": "Bearer " + create_access_token(subject=key, secret_key=bench.SECRET, expire_minutes=60)}
        logs = bench.simulated_logs(args.n + 2)
        import base64
        import uuid

        cases = [
            ("trend", lambda i: ("GET", f"/api/athletes/{athlete_ids[i % len(athlete_ids)]}/trends", None)),
            ("trend, filtered", lambda i: ("GET", f"/api/athletes/{athlete_ids[i % len(athlete_ids)]}/trends"
                                           "?date_from=2026-03-01&date_to=2026-09-30&implement_kg=1", None)),
            ("squad comparison", lambda i: ("GET", f"/api/squads/{squad_ids[i % len(squad_ids)]}/comparison", None)),
            ("trend figure JSON", lambda i: ("GET", f"/api/athletes/{athlete_ids[i % len(athlete_ids)]}/figures/trend", None)),
            ("upload + processing", lambda i: ("POST", "/api/throws", dict(
                id=str(uuid.uuid4()), athlete_id=int(athlete_ids[0]), implement_kg=2.0,
                capture_log_b64=base64.b64encode(logs[i % len(logs)]).decode()))),
        ]
        with TestClient(app) as client:
            for label, make in cases:
                walls = {}
                for enc in ("gzip", "identity"):
                    headers = {**auth, "Accept-Encoding": enc}
                    for i in range(3):
                        m, u, body = make(i)
                        client.request(m, u, headers=headers, json=body)
                    t0 = time.perf_counter()
                    for i in range(args.n):
                        m, u, body = make(i)
                        res = client.request(m, u, headers=headers, json=body)
                        assert res.status_code in (200, 201), (u, res.status_code, res.text[:200])
                    walls[enc] = (time.perf_counter() - t0) * 1000 / args.n
                headers = {**auth, "Accept-Encoding": "gzip"}
                with Sampler() as sampler:
                    for i in range(args.n):
                        m, u, body = make(i)
                        res = client.request(m, u, headers=headers, json=body)
                busy = sum(sampler.counts.values())
                parts = ", ".join(f"{k} {100 * v / busy:.0f} %" for k, v in sorted(sampler.counts.items(),
                                                                                   key=lambda e: -e[1])
                                  if v / busy >= 0.01)
                print(f"{label}: {walls['gzip']:.1f} ms with gzip, {walls['identity']:.1f} ms without; body "
                      f"{len(res.content):,} B ({res.headers.get('content-encoding', 'identity')}); "
                      f"busy samples: {parts}")
        app.state.engine.dispose()
    finally:
        if cluster is not None:
            cluster.stop()
        tmp.cleanup()
    print(f"load average {os.getloadavg()[0]:.1f}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())

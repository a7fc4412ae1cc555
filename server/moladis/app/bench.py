"""Server benchmark: trends, squad board and figures over 5 squads x 10 athletes x N throws, and uploads.

    .venv/bin/python -m moladis.app.bench   # the whole table: N = 1,000 and 10,000 on SQLite and
                                            # PostgreSQL, writes bench/server.md
    .venv/bin/python -m moladis.app.bench --throws-per-athlete 1000 --backends sqlite   # one part

Synthetic throw rows are bulk-loaded straight into the database (COPY / executemany) and the
summaries rebuilt from them (crud/summaries.py), which is what the trend and squad views read;
uploads go through the real path (decode, check, process, store, summaries) with simulated 6 s
captures. Requests go through the whole ASGI app in-process (InProcessClient: httpx over
ASGITransport on this thread's event loop, sync routes in anyio's thread pool, as under uvicorn),
so the times include routing, auth, access checks, queries, JSON and compression, not a network.
Targets (issue 25): trend, filtered trend and squad comparison p95 <= 20 ms at every size, the
largest size within 1.5x of the smallest; squad of 50 and figure JSON p95 <= 50 ms; upload +
processing p50 <= 30 ms.
"""

from __future__ import annotations

import argparse
import base64
import contextlib
import dataclasses
import datetime as dt
import os
import platform
import sys
import tempfile
import time
import uuid
from pathlib import Path

import numpy as np

from moladis.app.core.config import REPO_ROOT, Settings
from moladis.app.core.db import make_engine, make_sessionmaker, run_migrations
from moladis.app.core.security import hash_password
from moladis.app.crud.logins import issue_token
from moladis.app.crud.summaries import rebuild as rebuild_summaries
from moladis.app.models import Athlete, Squad, User, unix_ms

SECRET = "bench-secret-key-not-used-anywhere-else"
SQUADS, ATHLETES_PER_SQUAD = 5, 10
SIZES = (1000, 10_000)  # throws per athlete of the whole table (issue 25)
START = dt.datetime(2026, 1, 1, tzinfo=dt.UTC)


SOURCE_SHARES = (("imu", 0.6), ("reconstructed", 0.3), ("highg", 0.1))  # of the synthetic throws
THROW_COLUMNS = ("id", "athlete_id", "captured_at", "captured_unix_ms", "uploaded_at", "implement_kg", "notes",
                 "tags", "is_demo", "capture_id", "sensor_model", "firmware", "sample_count", "sample_rate_hz",
                 "crc32", "pipeline_version", "peak_speed_mps", "peak_time_s", "clipped_ms", "flags",
                 "peak_speed_low_mps", "peak_speed_high_mps", "peak_speed_reconstructed", "accel_source")


def _athlete_rows(rng: np.random.Generator, athlete_id: int, n: int) -> list[tuple]:
    """n synthetic throws of one athlete over 2026, as DB-API tuples in THROW_COLUMNS order:
    a third reconstructed (with a +-4 % interval), a tenth measured by the add-on."""
    base = rng.uniform(15, 21)
    days = np.sort(rng.uniform(0, 365, n))
    speeds = base + 0.004 * days + rng.normal(0, 0.7, n)
    kgs = rng.choice([0.75, 1.0, 1.5, 2.0], n)
    sources = rng.choice([s for s, _ in SOURCE_SHARES], n, p=[p for _, p in SOURCE_SHARES])
    start_ms = unix_ms(START)
    times_ms = start_ms + np.round(days * 86_400_000).astype(np.int64)
    ids = rng.bytes(16 * n)
    rows = []
    for i in range(n):
        v, src, t_ms = float(speeds[i]), str(sources[i]), int(times_ms[i])
        half = 0.04 * v if src == "reconstructed" else 0.0005 * v
        captured = START + dt.timedelta(milliseconds=t_ms - start_ms)
        rows.append((uuid.UUID(bytes=ids[16 * i:16 * i + 16], version=4), athlete_id, captured, t_ms, START,
                     float(kgs[i]), "", "[]", False, 0, "LSM9DS1", "1.0.0", 2856, 476.0, 0, "bench", v, 3.0,
                     0.0, "[]", v - half, v + half, src == "reconstructed", "highg" if src == "highg" else "imu"))
    return rows


def _bulk_insert(engine, rows: list[tuple]) -> None:  # noqa: ANN001
    """Throw rows straight through the driver: COPY on PostgreSQL, executemany on SQLite (the
    ORM's per-row work would make 500,000 rows take many minutes)."""
    raw = engine.raw_connection()
    try:
        cur = raw.cursor()
        cols = ", ".join(THROW_COLUMNS)
        if engine.dialect.name == "postgresql":
            with cur.copy(f"COPY throws ({cols}) FROM STDIN") as copy:
                for r in rows:
                    copy.write_row((*r[:2], r[2].replace(tzinfo=None), r[3], r[4].replace(tzinfo=None), *r[5:]))
        else:
            marks = ", ".join("?" * len(THROW_COLUMNS))
            cur.executemany(f"INSERT INTO throws ({cols}) VALUES ({marks})", [
                (r[0].hex, r[1], f"{r[2]:%Y-%m-%d %H:%M:%S.%f}", r[3], f"{r[4]:%Y-%m-%d %H:%M:%S.%f}", *r[5:8],
                 int(r[8]), *r[9:22], int(r[22]), r[23]) for r in rows])
        raw.commit()
    finally:
        raw.close()


def populate(url: str, throws_per_athlete: int = SIZES[0]) -> tuple[int, list[int], list[int], int]:
    """Coach, 5 squads x 10 athletes x N throws (bulk-loaded), the summaries rebuilt from them,
    and one empty squad the 50-athlete case moves everyone into."""
    engine = make_engine(url)
    factory = make_sessionmaker(engine)
    rng = np.random.default_rng(50_1000)
    with factory() as db:
        coach = User(email="bench@example.org", hashed_password=hash_password("bench-password"), role="coach")
        db.add(coach)
        db.flush()
        squads = [Squad(name=f"Squad {i}", coach_id=coach.id) for i in range(SQUADS)]
        db.add_all(squads)
        db.flush()
        athletes = [Athlete(squad_id=s.id, name=f"Athlete {s.id}-{k}") for s in squads for k in range(ATHLETES_PER_SQUAD)]
        db.add_all(athletes)
        big = Squad(name="Everyone", coach_id=coach.id)
        db.add(big)
        db.commit()
        coach_id, squad_ids, athlete_ids, big_id = coach.id, [s.id for s in squads], [a.id for a in athletes], big.id
    for athlete_id in athlete_ids:
        _bulk_insert(engine, _athlete_rows(rng, athlete_id, throws_per_athlete))
    with engine.begin() as conn:
        rebuild_summaries(conn)  # a bulk load passes the ORM's hook by
    steady_state(engine)
    engine.dispose()
    return coach_id, squad_ids, athlete_ids, big_id


def steady_state(engine) -> None:  # noqa: ANN001
    """The database as a production one looks between bulk changes: planner statistics
    gathered and, on PostgreSQL, the bulk load vacuumed. A production database had its history
    loaded long ago and autovacuum has long since been through it. Here the load is seconds
    old: with planner statistics alone (ANALYZE, all this did before issue 25's round 9),
    autovacuum woke within its one-minute nap and vacuumed the 50,000 or 500,000 new rows (and
    the summaries the rebuild rewrote) while the timed requests ran, on the same 2 cores. VACUUM
    ANALYZE does that work before the clock starts (it runs outside a transaction, hence
    autocommit); SQLite has no vacuum debt after inserts and keeps ANALYZE."""
    if engine.dialect.name == "postgresql":
        with engine.connect().execution_options(isolation_level="AUTOCOMMIT") as conn:
            conn.exec_driver_sql("VACUUM ANALYZE")
        return
    with engine.begin() as conn:
        conn.exec_driver_sql("ANALYZE")


class InProcessClient:
    """The app on an event loop in this thread, as uvicorn runs it (its lifespan included), and
    an httpx client on the same loop. Not TestClient: that runs the app on a second thread and
    hands every request over to it, which cost 2.5-6 ms CPU per request on the loaded bench
    machine, a cost no deployment has. The body is read as it arrives (aiter_raw), so the
    client's gzip decoding is not counted as the server's work.

    Every request runs inside one long-lived task (`_serve`), as under uvicorn, whose serve()
    task lives as long as the server: anyio ties its thread pool's workers to the root task
    (they stop when it ends), so a request run as a task of its own (`run_until_complete` of
    each request, as this client did before issue 25's round 9) started and stopped a new
    worker thread for every sync route, a cost uvicorn does not have: thread_ab.py in
    /work/notes/r9-base.md, and test_bench_client_cpu.py checks the workers are reused."""

    def __init__(self, app) -> None:  # noqa: ANN001
        import asyncio

        self.app, self.loop = app, asyncio.new_event_loop()

    def __enter__(self) -> InProcessClient:
        import asyncio

        import httpx

        self.lifespan = self.app.router.lifespan_context(self.app)
        self.inbox: asyncio.Queue = asyncio.Queue()
        self.server = self.loop.create_task(self._serve())
        self.run(self.lifespan.__aenter__())
        self.client = httpx.AsyncClient(transport=httpx.ASGITransport(app=self.app), base_url="http://bench")
        self.replay = Replay()
        self.replay_client = httpx.AsyncClient(transport=httpx.ASGITransport(app=self.replay), base_url="http://bench")
        return self

    def __exit__(self, *exc: object) -> None:
        self.run(self.replay_client.aclose())
        self.run(self.client.aclose())
        self.run(self.lifespan.__aexit__(None, None, None))
        self.server.cancel()
        try:
            self.loop.run_until_complete(self.server)
        except BaseException:  # noqa: BLE001 - the cancellation itself
            pass
        self.loop.close()

    async def _serve(self) -> None:
        """Awaits each coroutine given to `run` in this one task (anyio's root task: current_task()
        when no task was started by run_until_complete), so the thread pool's workers outlive
        each request."""
        while True:
            coro, done = await self.inbox.get()
            try:
                done.set_result(await coro)
            except BaseException as error:  # noqa: BLE001 - handed to the caller of run()
                done.set_exception(error)

    def run(self, coro):  # noqa: ANN001, ANN201
        """Run `coro` to its end inside the serving task; its result (or its error)."""
        done = self.loop.create_future()
        self.inbox.put_nowait((coro, done))
        return self.loop.run_until_complete(done)

    def request(self, method: str, url: str, *, headers: dict, json: object = None, client=None):  # noqa: ANN001, ANN201
        async def send():  # noqa: ANN202
            async with (client or self.client).stream(method, url, headers=headers, json=json) as res:
                body = b"".join([chunk async for chunk in res.aiter_raw()])
            return res.status_code, list(res.headers.raw), body

        status, raw_headers, body = self.run(send())
        return argparse.Namespace(status_code=status, content=body, headers=raw_headers,
                                  text=body[:200].decode("utf-8", "replace"))

    def client_cpu_ms(self, method: str, url: str, *, headers: dict, json: object, answer) -> float:  # noqa: ANN001
        """The process CPU ms of the same request sent to `Replay`, which answers at once with
        `answer` (a response of the app: status, headers, body): what the bench's own client and
        in-process transport cost, which the app's CPU column also holds (issue 25 round 4)."""
        self.replay.answer = (answer.status_code, answer.headers, answer.content)
        c0 = time.process_time()
        self.request(method, url, headers=headers, json=json, client=self.replay_client)
        return (time.process_time() - c0) * 1000


class Replay:
    """An ASGI app that reads the request and answers with a recorded response, doing nothing
    else: its requests cost the client's work alone (building and sending the request, reading
    the answer) plus a few microseconds of its own."""

    answer: tuple[int, list, bytes] = (200, [], b"")

    async def __call__(self, scope, receive, send) -> None:  # noqa: ANN001
        if scope["type"] != "http":
            return
        more = True
        while more:
            more = (await receive()).get("more_body", False)
        status, headers, body = self.answer
        await send({"type": "http.response.start", "status": status, "headers": headers})
        await send({"type": "http.response.body", "body": body})


CPU: dict[int, list[float]] = {}  # id(wall list) -> CPU ms per request of the same run
CLIENT: dict[int, list[float]] = {}  # id(wall list) -> the client's CPU ms of each of those requests


def _send(client, method: str, target: str, headers: dict, body: object):  # noqa: ANN001, ANN202
    """One request: (wall ms, process CPU ms, response); a status other than 200/201 stops the bench."""
    c0, t0 = time.process_time(), time.perf_counter()
    res = client.request(method, target, headers=headers, json=body)
    wall, cpu = (time.perf_counter() - t0) * 1000, (time.process_time() - c0) * 1000
    if res.status_code not in (200, 201):
        raise RuntimeError(f"{method} {target}: {res.status_code} {res.text[:200]}")
    return wall, cpu, res


def _keep(client, method: str, headers: dict, times: list[float], cpu: list[float], answers: list) -> list[float]:  # noqa: ANN001
    """Files the CPU of `times`' requests in CPU and, sent again to the Replay app with the answer
    each got, the client's own CPU in CLIENT."""
    CPU[id(times)] = cpu
    CLIENT[id(times)] = [client.client_cpu_ms(method, target, headers=headers, json=body, answer=res)
                         for target, body, res in answers]
    return times


def _timed(client, method: str, url: str, headers: dict, n: int, **kw) -> list[float]:  # noqa: ANN001, ANN003
    """Wall-clock ms per request; the process CPU ms of each request is kept in CPU (the app runs
    in a thread of this process, so CPU time is the request's own work, whatever else loads the
    shared machine). That CPU includes the in-process client's own; after the timed requests
    each is sent again to the Replay app with the answer it got, and that CPU is kept in
    CLIENT, so the server's share is the difference request by request."""
    return _timed_interleaved([(client, headers)], method, url, n, **kw)[0]


def _timed_interleaved(stands: list[tuple], method: str, url: str, n: int, **kw) -> list[list[float]]:  # noqa: ANN003
    """`_timed` over several (client, headers) stands at once, one request to each in turn (the
    order reversed every round), so that a slower spell of the shared machine falls on every
    stand alike: the flatness check compares two sizes, and run one after the other (before issue
    25's eleventh round) a drift of the machine between them read as growth with history (the
    fixed-cost baseline, independent of history, rose 1.4 -> 2.4 ms between the sizes' runs)."""
    times: list[list[float]] = [[] for _ in stands]
    cpu: list[list[float]] = [[] for _ in stands]
    answers: list[list] = [[] for _ in stands]
    for i in range(n):
        target = url(i) if callable(url) else url
        body = kw["json"](i) if callable(kw.get("json")) else kw.get("json")
        order = range(len(stands)) if i % 2 == 0 else reversed(range(len(stands)))
        for k in order:
            client, headers = stands[k]
            wall, c, res = _send(client, method, target, headers, body)
            times[k].append(wall)
            cpu[k].append(c)
            answers[k].append((target, body, res))
    return [_keep(client, method, headers, times[k], cpu[k], answers[k]) for k, (client, headers) in enumerate(stands)]


def _p(values: list[float], q: float) -> float:
    return float(np.percentile(values, q))


def _row(name: str, size: int, case: str, detail: str, times: list[float], target: float | None,
         metric: str) -> dict:
    cpu = CPU[id(times)]
    client = CLIENT.get(id(times))  # None: not a request (decode + pipeline alone)
    server = cpu if client is None else [max(0.0, c - k) for c, k in zip(cpu, client, strict=True)]
    return dict(backend=name, size=size, case=case, detail=detail, n=len(times), p50=_p(times, 50),
                p95=_p(times, 95), cpu50=_p(cpu, 50), cpu95=_p(cpu, 95), target=target, metric=metric,
                client50=_p(client, 50) if client else None, server50=_p(server, 50), server95=_p(server, 95))


FLAT_RATIO = 1.5  # the largest size's p95 within this factor of the smallest's (issue 25)
FLAT_CASES = ("trend", "trend, filtered", "squad comparison")


@dataclasses.dataclass
class Stand:
    """One backend's database at one size, populated, with its app and a coach's token."""

    size: int
    app: object
    headers: dict
    squad_ids: list[int]
    athlete_ids: list[int]
    big_id: int
    populate_s: float


def open_stand(url: str, throws_per_athlete: int) -> Stand:
    from moladis.app.main import create_app

    run_migrations(url)
    t0 = time.perf_counter()
    coach_id, squad_ids, athlete_ids, big_id = populate(url, throws_per_athlete)
    populate_s = time.perf_counter() - t0
    settings = Settings(database_url=url, secret_key=SECRET, web_dist=Path("/nonexistent"))
    app = create_app(settings, serve_web=False)
    engine = make_engine(url)
    with make_sessionmaker(engine)() as db:
        token = issue_token(db, user=db.get(User, coach_id), secret_key=SECRET, expire_minutes=60)
    engine.dispose()
    headers = {"Authorization": "Bearer " + token, "Accept-Encoding": "gzip"}
    return Stand(throws_per_athlete, app, headers, squad_ids, athlete_ids, big_id, populate_s)


def bench_backend(name: str, urls: list[str], logs: list[bytes], sizes: list[int]) -> list[dict]:
    """Every case on one backend at every size (urls[k] holds sizes[k]), the sizes' requests
    interleaved (`_timed_interleaved`)."""
    from moladis.app.crud.throws import decode_and_process

    stands = [open_stand(url, size) for url, size in zip(urls, sizes, strict=True)]
    rng = np.random.default_rng(7)
    results = []
    # The same ids in every size's database: populate makes them in the same order.
    athlete_ids, squad_ids = stands[0].athlete_ids, stands[0].squad_ids
    assert all((s.athlete_ids, s.squad_ids) == (athlete_ids, squad_ids) for s in stands)
    with contextlib.ExitStack() as exits:
        clients = [(exits.enter_context(InProcessClient(s.app)), s.headers) for s in stands]
        pick = rng.choice(athlete_ids, 400)
        spick = rng.choice(squad_ids, 200)
        _timed_interleaved(clients, "GET", lambda i: f"/api/athletes/{pick[i]}/trends", 20)  # warm-up

        def rows(case: str, detail, times: list[list[float]], target: float | None, metric: str) -> None:  # noqa: ANN001
            for s, t in zip(stands, times, strict=True):
                results.append(_row(name, s.size, case, detail(s.size) if callable(detail) else detail, t, target,
                                    metric))

        cases = [
            ("baseline: read one squad", "auth, access check, one row: the fixed cost", "GET",
             lambda i: f"/api/squads/{spick[i]}", 60, None),
            ("trend", lambda n: f"1 athlete, {n:,} throws", "GET", lambda i: f"/api/athletes/{pick[i]}/trends", 120,
             20.0),
            ("trend, filtered", "date range + implement", "GET",
             lambda i: f"/api/athletes/{pick[i]}/trends?date_from=2026-03-01&date_to=2026-09-30&implement_kg=1",
             120, 20.0),
            ("squad comparison", lambda n: f"10 athletes, {10 * n:,} throws", "GET",
             lambda i: f"/api/squads/{spick[i]}/comparison", 100, 20.0),
            ("squad comparison, measured only", "10 athletes", "GET",
             lambda i: f"/api/squads/{spick[i]}/comparison?measured_only=true", 60, None),
            ("squad comparison, date range", "10 athletes, Mar-Sep (whole months)", "GET",
             lambda i: f"/api/squads/{spick[i]}/comparison?date_from=2026-03-01&date_to=2026-09-30", 30, None),
            ("squad comparison, date range mid-month", "10 athletes, 15 Mar-15 Sep", "GET",
             lambda i: f"/api/squads/{spick[i]}/comparison?date_from=2026-03-15&date_to=2026-09-15", 30, None),
            ("squad figure JSON", "10 athletes", "GET", lambda i: f"/api/squads/{spick[i]}/figures/comparison", 60, 50.0),
            ("trend figure JSON", "1 athlete", "GET", lambda i: f"/api/athletes/{pick[i]}/figures/trend", 60, 50.0),
        ]
        for case, detail, method, url_fn, n, target in cases:
            rows(case, detail, _timed_interleaved(clients, method, url_fn, n), target, "p95")
        # Uploads: the real path, distinct 6 s captures (the same ones into every size's database).
        athlete = int(athlete_ids[0])
        bodies = [dict(id=str(uuid.UUID(bytes=rng.bytes(16), version=4)), athlete_id=athlete, implement_kg=2.0,
                       capture_log_b64=base64.b64encode(log).decode()) for log in logs]
        _timed_interleaved(clients, "POST", "/api/throws", 3, json=lambda i: bodies[i])  # warm-up
        times = _timed_interleaved(clients, "POST", "/api/throws", len(bodies) - 3, json=lambda i: bodies[i + 3])
        rows("upload + processing", "6 s capture, 2,856 samples", times, 30.0, "p50")
        # What the server adds around the pipeline: the same captures decoded and processed alone.
        for s in stands:
            proc, cpu = [], []
            for log in logs[3:]:
                c0, t0 = time.process_time(), time.perf_counter()
                decode_and_process(log)
                proc.append((time.perf_counter() - t0) * 1000)
                cpu.append((time.process_time() - c0) * 1000)
            CPU[id(proc)] = cpu
            results.append(_row(name, s.size, "decode + pipeline alone", "(i22's part of the upload)", proc, None,
                                "p50"))
        # Worst case, measured last because it moves every athlete into one squad of 50.
        for s in stands:
            with make_sessionmaker(s.app.state.engine)() as db:
                db.query(Athlete).update({Athlete.squad_id: s.big_id})
                db.commit()
        big = stands[0].big_id
        assert all(s.big_id == big for s in stands)
        times = _timed_interleaved(clients, "GET", f"/api/squads/{big}/comparison", 50)
        rows("squad comparison, one squad of 50", lambda n: f"{50 * n:,} throws", times, 50.0, "p95")
    for s in stands:
        s.app.state.engine.dispose()
        print(f"{name}: populated {50 * s.size:,} throws and their summaries in {s.populate_s:.1f} s", file=sys.stderr)
    return results


# When the bench's uploads were captured: a training session after the synthetic history (all
# of 2026), 90 s apart, as a real upload arrives after what is stored. Before issue 25's tenth
# round they carried no time and were stamped with the wall clock's now, inside the history: on
# 24 Dec 2026 (the ninth round's quiet run) the day's cells already held throws of later that
# day (1 in 4 of them at 10,000 throws per athlete, 27 a day), so every upload at 10,000 went to
# the day's recount (20 statements, not 14) and few at 1,000 did: the upload's cost moved with
# the calendar and with the throws per day. The recount of an earlier capture is measured on its
# own (bench_split.py --earlier).
UPLOADS_START_MS = unix_ms(dt.datetime(2027, 1, 4, 17, 0, tzinfo=dt.UTC))
UPLOADS_APART_MS = 90_000


def simulated_logs(n: int, start_unix_ms: int = UPLOADS_START_MS) -> list[bytes]:
    """n distinct 6 s LSM9DS1 captures (simulate_throw(700 + i)), the i-th captured at
    start_unix_ms + i x UPLOADS_APART_MS."""
    from moladis.frames import capture_log_from_imu
    from moladis.kinematics import simulate_throw

    logs = []
    for seed in range(n):
        samples, _ = simulate_throw(700 + seed)
        logs.append(capture_log_from_imu(samples, sensor_model="LSM9DS1", capture_id=seed + 1,
                                         device_id=bytes.fromhex("be0c00000001"),
                                         start_unix_ms=start_unix_ms + seed * UPLOADS_APART_MS))
    return logs


def flatness(results: list[dict], key: str = "p95") -> list[tuple[str, str, float, float, float, bool]]:
    """(backend, case, smallest-size p95, largest-size p95, ratio, within FLAT_RATIO); `key`
    "cpu95" compares the CPU p95s."""
    out = []
    sizes = sorted({r["size"] for r in results})
    if len(sizes) < 2:
        return out
    for backend in dict.fromkeys(r["backend"] for r in results):
        for case in FLAT_CASES:
            small = next(r for r in results if (r["backend"], r["size"], r["case"]) == (backend, sizes[0], case))
            large = next(r for r in results if (r["backend"], r["size"], r["case"]) == (backend, sizes[-1], case))
            ratio = large[key] / small[key]
            out.append((backend, case, small[key], large[key], ratio, ratio <= FLAT_RATIO))
    return out


def render(results: list[dict], meta: str, loads: list[str], profile: str) -> str:
    lines = [
        "# Server benchmark",
        "",
        "Generated by `.venv/bin/python -m moladis.app.bench --throws-per-athlete "
        + " ".join(str(s) for s in sorted({r["size"] for r in results})) + "` (server/moladis/app/bench.py). " + meta,
        "",
        "Data: 5 squads x 10 athletes x N throws per athlete over 2026 (four implements; 60 % measured by",
        "the IMU, 30 % reconstructed with a +-4 % interval, 10 % measured by the high-g add-on), bulk-loaded,",
        "then the per-athlete summaries rebuilt from them. Uploads through the real path (base64 decode,",
        "frame decode + CRC, kinematics pipeline, one-transaction insert with its summary cells) with",
        "distinct simulated 6 s LSM9DS1 captures. Requests run in-process through the full ASGI app",
        "(httpx over ASGITransport on the app's own event loop, sync routes in its thread pool, as under",
        "uvicorn) with `Accept-Encoding: gzip`: routing, token check, access filter, queries,",
        "statistics, JSON, compression; no network. Since issue 25's second round, not TestClient, whose",
        "hand-over of each request to a second thread cost 2.5-6 ms CPU per request under load, and the",
        "client's gzip decoding is no longer counted: CPU figures before that round are not comparable.",
        "",
        "Wall-clock times are what a client waits; CPU times are the process CPU spent on each request",
        "(the app runs in-process). On a loaded shared machine both rise; CPU less so.",
        "Both include the bench's own client (httpx and its in-process transport, on the app's thread).",
        "Since issue 25's fourth round every timed request is sent again to an app that only answers",
        "with the response recorded for it (`bench.Replay`): its CPU is the client CPU column, and the",
        "server CPU columns are CPU minus client CPU, request by request. Neither includes an HTTP",
        "server's parsing (uvicorn's), which the in-process transport replaces. The pass column is",
        "judged on the wall-clock figure, client included, as before.",
        "Since issue 25's ninth round every request runs in one long-lived task, as under uvicorn, so",
        "the thread pool's workers are reused (before, each request started and stopped one), and",
        "PostgreSQL is VACUUM ANALYZEd after the bulk load (before, autovacuum did it while the timed",
        "requests ran): `steady_state` and `InProcessClient` in bench.py say why.",
        "Since issue 25's tenth round the uploads are captured after the synthetic history (4 Jan 2027,",
        "90 s apart: `UPLOADS_START_MS`); before, they took the wall clock's time, inside the history,",
        "and late in December their day already held later throws, so they recounted it.",
        "Since issue 25's eleventh round both sizes of a backend are populated first and their requests",
        "interleaved, one to each in turn (`_timed_interleaved`): run one after the other, a slower spell",
        "of the shared machine during the second size read as growth with history (the history-free",
        "baseline rose 1.4 -> 2.4 ms between the sizes' runs). The load averages are per backend.",
        "",
        "Load average (1 min) at each step: " + "; ".join(loads) + ".",
        "",
        "| backend | N | case | detail | n | p50 (ms) | p95 (ms) | CPU p50 (ms) | CPU p95 (ms) | client CPU p50 (ms) "
        "| server CPU p50 (ms) | server CPU p95 (ms) | target | pass |",
        "|---|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---|---|",
    ]
    for r in results:
        if r["target"] is None:
            target, ok = "-", "-"
        else:
            value = r[r["metric"]]
            target, ok = f"{r['metric']} <= {r['target']:.0f} ms", "yes" if value <= r["target"] else "NO"
        lines.append(f"| {r['backend']} | {r['size']:,} | {r['case']} | {r['detail']} | {r['n']} | {r['p50']:.1f} | "
                     f"{r['p95']:.1f} | {r['cpu50']:.1f} | {r['cpu95']:.1f} | "
                     f"{'-' if r.get('client50') is None else format(r['client50'], '.1f')} | {r['server50']:.1f} | "
                     f"{r['server95']:.1f} | {target} | {ok} |")
    flat = flatness(results)
    if flat:
        lines += ["", f"Flat in history: p95 at the largest N over p95 at the smallest (target <= {FLAT_RATIO}x).", "",
                  "| backend | case | p95 small N (ms) | p95 large N (ms) | ratio | pass |", "|---|---|---:|---:|---:|---|"]
        lines += [f"| {b} | {c} | {s:.1f} | {l:.1f} | {x:.2f} | {'yes' if ok else 'NO'} |" for b, c, s, l, x, ok in flat]
        lines += ["", "The same on CPU p95 (what the request itself costs, whatever else loads the machine).", "",
                  "| backend | case | CPU p95 small N (ms) | CPU p95 large N (ms) | ratio | pass |",
                  "|---|---|---:|---:|---:|---|"]
        lines += [f"| {b} | {c} | {s:.1f} | {l:.1f} | {x:.2f} | {'yes' if ok else 'NO'} |"
                  for b, c, s, l, x, ok in flatness(results, "cpu95")]
    if profile:
        lines += ["", profile.rstrip()]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=REPO_ROOT / "bench" / "server.md")
    parser.add_argument("--uploads", type=int, default=33)
    parser.add_argument("--throws-per-athlete", type=int, nargs="+", default=list(SIZES),
                        help="one or more sizes (throws per athlete; default: the whole table's 1,000 and "
                             "10,000); each is a fresh database")
    parser.add_argument("--backends", nargs="+", default=["sqlite", "postgresql"], choices=["sqlite", "postgresql"])
    parser.add_argument("--profile-notes", type=Path, default=REPO_ROOT / "bench" / "server-profile.md",
                        help="appended to the output as it is (the profile section, from bench_profile.py)")
    args = parser.parse_args(argv)
    from moladis.app import pgcluster

    started = time.perf_counter()
    logs = simulated_logs(args.uploads)
    loads = [f"start {os.getloadavg()[0]:.1f}"]
    results = []
    sizes = sorted(args.throws_per_athlete)
    if "sqlite" in args.backends:
        with tempfile.TemporaryDirectory() as tmp:
            results += bench_backend("sqlite", [f"sqlite:///{tmp}/bench-{n}.db" for n in sizes], logs, sizes)
        loads.append(f"after sqlite {os.getloadavg()[0]:.1f}")
    if "postgresql" in args.backends:
        with contextlib.ExitStack() as exits:
            clusters = []
            for _ in sizes:
                clusters.append(pgcluster.start_cluster())
                exits.callback(clusters[-1].stop)
            results += bench_backend("postgresql", [c.url for c in clusters], logs, sizes)
        loads.append(f"after postgresql {os.getloadavg()[0]:.1f}")
    # One size after the other in the table; each backend's sizes were measured interleaved.
    results.sort(key=lambda r: r["size"])
    meta = (f"Machine: {platform.machine()}, {platform.python_implementation()} {platform.python_version()}, "
            f"{os.cpu_count()} shared cores; PostgreSQL from /usr/lib/postgresql (fsync off, a test cluster); "
            f"run {dt.datetime.now(dt.UTC):%Y-%m-%d %H:%M} UTC; the whole run took "
            f"{(time.perf_counter() - started) / 60:.1f} min.")
    profile = args.profile_notes.read_text() if args.profile_notes.exists() else ""
    text = render(results, meta, loads, profile)
    args.out.write_text(text)
    print(text)
    failed = [r for r in results if r["target"] is not None and r[r["metric"]] > r["target"]]
    failed += [f for f in flatness(results) if not f[5]]
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

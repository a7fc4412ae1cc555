"""Idempotent uploads under concurrency: in-process threads (both backends) and the server with
4 uvicorn workers on PostgreSQL (scale-out: stateless workers sharing one database)."""

from __future__ import annotations

import os
import random
import subprocess
import sys
import threading
import time
import uuid
from concurrent.futures import ThreadPoolExecutor

import fastapi.routing
import httpx
import pytest
from fastapi.routing import APIRoute
from sqlalchemy import func, select

from moladis.app import schemas
from moladis.app.api.release import ReleasingRoute
from moladis.app.crud.throws import create_throw
from moladis.app.models import Device, Throw, ThrowData
from moladis.frames import decode_capture_log, encode_capture_log

from moladis.app import pgcluster as pg
from .helpers import SECRET, upload_body


def test_racing_uploads_of_one_uuid_store_one_throw(backend, world, simulated):
    coach = world.user("coach")
    athlete = world.athlete(world.squad(coach), "Ana")
    payload = schemas.ThrowCreate(**upload_body(athlete.id, simulated[1]))
    barrier = threading.Barrier(6)
    results: list[bool] = []

    def upload() -> None:
        with backend.session() as db:
            user = db.get(type(coach.user), coach.id)
            barrier.wait()
            _, created = create_throw(db, user=user, payload=payload)
            results.append(created)

    threads = [threading.Thread(target=upload) for _ in range(6)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert sorted(results) == [False] * 5 + [True]
    with backend.session() as db:
        assert db.scalar(select(func.count(Throw.id))) == 1
        assert db.scalar(select(func.count(ThrowData.throw_id))) == 1
        assert db.scalar(select(func.count(Device.id))) == 1


def _distinct_logs(base: bytes, n: int) -> list[bytes]:
    """n distinct capture logs of one simulated throw (re-stamped capture id and time)."""
    session = decode_capture_log(base)
    logs = []
    for i in range(n):
        session.header.capture_id = 100 + i
        session.header.start_unix_ms = 1_780_000_000_000 + i * 1000
        logs.append(encode_capture_log(session))
    return logs


@pytest.mark.parametrize("backend", ["postgresql"], indirect=True)
def test_four_workers_200_concurrent_uploads_with_repeated_uuids(backend, world, simulated, tmp_path):
    coach = world.user("coach")
    athletes = [world.athlete(world.squad(coach), f"A{i}") for i in range(5)]
    distinct = 50
    logs = _distinct_logs(simulated[2], distinct)
    bodies = [upload_body(athletes[i % 5].id, logs[i], id=uuid.UUID(int=i + 1)) for i in range(distinct)]
    requests = [bodies[i % distinct] for i in range(200)]  # every UUID four times
    random.Random(4).shuffle(requests)

    proc, base = _serve(backend, tmp_path)
    try:
        _wait_workers(base, proc)
        workers = _worker_pids(proc.pid)
        assert len(workers) == 4, workers  # four uvicorn worker processes, not one
        cpu_before = {pid: _cpu_s(pid) for pid in workers}
        # All 200 in flight at once: one connection and one thread each, released together.
        start = threading.Barrier(len(requests))

        shed = []  # 503 "try again shortly": the pool's 10 s wait ran out (issue 24 row 3)

        def send(body: dict) -> httpx.Response:
            start.wait()
            # 200 pipelines at once are ~10 s of CPU on a 2-core machine, so a 503 is the server
            # shedding load as designed; the app's upload queue sends again, and so does this.
            for attempt in range(6):
                res = http.post("/api/throws", json=body)
                if res.status_code != 503:
                    return res
                shed.append(res.text)
                time.sleep(0.5 * (attempt + 1))
            return res

        with httpx.Client(base_url=base, headers=coach.headers, timeout=120,
                          limits=httpx.Limits(max_connections=len(requests))) as http:
            with ThreadPoolExecutor(max_workers=len(requests)) as pool:
                responses = list(pool.map(send, requests))
        busy = [pid for pid in workers if _cpu_s(pid) - cpu_before[pid] > 0.05]
    finally:
        proc.terminate()
        proc.wait(timeout=30)
    assert len(busy) >= 2, busy  # the uploads were shared between workers on one database
    codes = [r.status_code for r in responses]
    print(f"4 workers, 200 uploads: {len(shed)} answered 503 and were sent again")
    assert set(codes) <= {200, 201}, [r.text for r in responses if r.status_code not in (200, 201)][:3]
    assert len(shed) <= 40, f"expected at most 40 of 200 uploads shed with 503, got {len(shed)}: {shed[:2]}"
    created = [r.json()["id"] for r in responses if r.status_code == 201]
    assert len(created) == distinct and len(set(created)) == distinct  # each UUID created exactly once
    with backend.session() as db:
        stored = set(db.scalars(select(Throw.id)))
        assert stored == {uuid.UUID(int=i + 1) for i in range(distinct)}  # none lost, no copies
        assert db.scalar(select(func.count(ThrowData.throw_id))) == distinct
        assert db.scalar(select(func.count(Device.id))) == 1  # one device, registered once
    by_id = {}
    for r in responses:
        by_id.setdefault(r.json()["id"], set()).add(r.json()["peak_speed_mps"])
    assert all(len(v) == 1 for v in by_id.values())  # repeats answered with the stored throw


# Above every wait the server bounds (pooled connection 10 s, statement 20 s: core/config.py), so a
# starved pool or a stuck statement fails this test as their 503, and only a true hang as a
# timeout. At 25 s it also caught plain load: every request here starts at once and the slowest
# finishes near the run's wall time (10-17 s at load 4-12 on 2 cores, pipeline on or off; round
# 4's two timeouts were at load 13-14).
READ_TIMEOUT_S = 60


@pytest.mark.parametrize("backend", ["postgresql"], indirect=True)
def test_four_workers_200_concurrent_reads(backend, world, simulated, tmp_path):
    """200 GETs in flight at once (throw detail, throw list, trends): more than the pool holds
    per worker. Routes that returned ORM rows used to keep their read transaction open while
    waiting for the thread that serializes them (api/release.py); that starved like uploads."""
    coach = world.user("coach")
    athletes = [world.athlete(world.squad(coach), f"R{i}") for i in range(5)]
    logs = _distinct_logs(simulated[2], 10)
    with backend.session() as db:
        user = db.get(type(coach.user), coach.id)
        for i, log in enumerate(logs):
            create_throw(db, user=user, payload=schemas.ThrowCreate(
                **upload_body(athletes[i % 5].id, log, id=uuid.UUID(int=1000 + i))))
    paths = ([f"/api/throws/{uuid.UUID(int=1000 + i % 10)}" for i in range(100)]
             + [f"/api/throws?athlete_id={athletes[i % 5].id}" for i in range(50)]
             + [f"/api/athletes/{athletes[i % 5].id}/trends" for i in range(50)])
    random.Random(5).shuffle(paths)

    proc, base = _serve(backend, tmp_path)
    try:
        _wait_workers(base, proc)
        assert len(_worker_pids(proc.pid)) == 4
        start = threading.Barrier(len(paths), timeout=30)

        def get(path: str) -> tuple[str, int | str, object, float]:
            start.wait()
            t0 = time.monotonic()
            try:
                r = http.get(path)
            except httpx.TimeoutException as error:  # named in the failure with the others, not raised alone
                return path, f"no answer in {READ_TIMEOUT_S} s ({type(error).__name__})", None, time.monotonic() - t0
            return path, r.status_code, r.json(), time.monotonic() - t0

        # Bounded: a starved pool shows as 503s (the server's pool timeout), a hang as timeouts.
        with httpx.Client(base_url=base, headers=coach.headers, timeout=READ_TIMEOUT_S,
                          limits=httpx.Limits(max_connections=len(paths))) as http:
            t0 = time.monotonic()
            with ThreadPoolExecutor(max_workers=len(paths)) as pool:
                results = list(pool.map(get, paths))
            wall_s = time.monotonic() - t0
    finally:
        proc.terminate()
        proc.wait(timeout=30)
    bad = [(p, code, body) for p, code, body, _ in results if code != 200]
    assert not bad, (f"expected 200 for all {len(paths)} reads, got {len(bad)} others: {bad[:3]}; "
                     f"server log: {proc.log_path.read_text()[-2000:]}")
    for path, _, body, _ in results:
        if path.endswith("/trends"):
            assert body["count"] == 2 and len(body["per_throw"]) == 2  # two throws per athlete
        elif "?" in path:
            assert len(body) == 2 and all(t["athlete_id"] == int(path.rsplit("=", 1)[1]) for t in body)
        else:
            assert body["id"] == path.rsplit("/", 1)[1] and len(body["server_trajectory"]["time_s"]) > 10
    slowest_s = max(r[3] for r in results)
    kinds = {"detail": lambda p: "?" not in p and not p.endswith("/trends"), "list": lambda p: "?" in p,
             "trend": lambda p: p.endswith("/trends")}
    by_kind = ", ".join(f"{k} {max(r[3] for r in results if is_kind(r[0])):.2f} s" for k, is_kind in kinds.items())
    print(f"200 concurrent reads on 4 workers: wall {wall_s:.2f} s, slowest request {slowest_s:.2f} s ({by_kind})")


@pytest.mark.parametrize("backend", ["postgresql"], indirect=True)
def test_no_connection_is_held_while_fastapi_serializes(backend, app, client, world, simulated, monkeypatch):
    """The invariant behind the test above, checked on every route's return: the route's job
    gave its connection back (api/release.py). Without it the detail and list
    routes hold one here, and with enough requests in flight that starves the pool."""
    assert all(isinstance(r, ReleasingRoute) for r in app.routes
               if isinstance(r, APIRoute) and r.path.startswith("/api"))  # new routers too
    coach = world.user("coach")
    athlete = world.athlete(world.squad(coach), "S")
    throw_id = client.post("/api/throws", json=upload_body(athlete.id, simulated[2]),
                           headers=coach.headers).json()["id"]
    held: list[int] = []
    run_endpoint = fastapi.routing.run_endpoint_function

    # Checked as the route's job returns (since issue 25 round 6 ReleasingRoute writes a response
    # model's JSON in that job, so FastAPI's serialize_response is not called for most routes):
    # whatever FastAPI does next, serializing included, holds no connection.
    async def checking(**kwargs):  # noqa: ANN003, ANN202
        result = await run_endpoint(**kwargs)
        held.append(app.state.engine.pool.checkedout())
        return result

    monkeypatch.setattr(fastapi.routing, "run_endpoint_function", checking)
    for path in (f"/api/throws/{throw_id}", f"/api/throws?athlete_id={athlete.id}", "/api/squads",
                 f"/api/athletes/{athlete.id}", "/api/health", "/api/devices"):
        r = client.get(path, headers=coach.headers)
        assert r.status_code == 200, (path, r.text)
    assert len(held) == 6 and held == [0] * 6, held


def _serve(backend, tmp_path) -> tuple[subprocess.Popen, str]:  # noqa: ANN001
    """`moladis serve` with 4 workers on the test's PostgreSQL."""
    port = pg.free_port()
    env = {k: v for k, v in os.environ.items() if not k.startswith("MOLADIS_")}
    env.update(MOLADIS_DATABASE_URL=backend.url, MOLADIS_SECRET_KEY=SECRET, MOLADIS_DATA_DIR=str(tmp_path),
               MOLADIS_WEB_DIST=str(tmp_path / "none"))
    # The server's output to a file: a pipe nobody reads blocks every worker once 64 kB are written
    with open(tmp_path / "serve.log", "w") as log:
        proc = subprocess.Popen([sys.executable, "-m", "moladis.cli", "serve", "--port", str(port), "--workers", "4"],
                                env=env, cwd=tmp_path, stdout=log, stderr=subprocess.STDOUT, text=True)
    proc.log_path = tmp_path / "serve.log"  # type: ignore[attr-defined]
    return proc, f"http://127.0.0.1:{port}"


def _wait_workers(base: str, proc: subprocess.Popen, timeout_s: float = 90.0) -> None:
    deadline = time.monotonic() + timeout_s
    ok = 0
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise AssertionError(f"server exited with {proc.returncode}: {proc.log_path.read_text()}")
        try:
            ok = ok + 1 if httpx.get(f"{base}/api/health", timeout=2).status_code == 200 else 0
        except httpx.HTTPError:
            ok = 0
        if ok >= 8:  # a few answers in a row: the workers are up
            return
        time.sleep(0.25)
    raise AssertionError("server with 4 workers did not become healthy")


def _worker_pids(parent: int) -> list[int]:
    """uvicorn's worker processes: multiprocessing children of the serve process (the other
    child is multiprocessing's resource tracker)."""
    children = open(f"/proc/{parent}/task/{parent}/children").read().split()
    pids = []
    for pid in map(int, children):
        with open(f"/proc/{pid}/cmdline", "rb") as fh:
            if b"spawn_main" in fh.read():
                pids.append(pid)
    return pids


def _cpu_s(pid: int) -> float:
    """User + system CPU seconds of a process (/proc/<pid>/stat fields 14 and 15)."""
    with open(f"/proc/{pid}/stat") as fh:
        fields = fh.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def test_no_connection_is_held_while_an_upload_is_processed(backend, app, client, world, simulated, monkeypatch):
    """The pipeline takes tens of ms of CPU per capture (seconds with 200 uploads in flight on
    a loaded machine): a connection held through it is one the other uploads wait for, and at
    the pool timeout they get 503 (test_four_workers_200_concurrent_uploads_with_repeated_uuids)."""
    import moladis.app.crud.throws as throws

    coach = world.user("coach")
    athlete = world.athlete(world.squad(coach), "P")
    held: list[int] = []
    process = throws.decode_and_process

    def checking(log: bytes):  # noqa: ANN202
        held.append(app.state.engine.pool.checkedout())
        return process(log)

    monkeypatch.setattr(throws, "decode_and_process", checking)
    r = client.post("/api/throws", json=upload_body(athlete.id, simulated[2]), headers=coach.headers)
    assert r.status_code == 201, r.text
    assert held == [0], held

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

import httpx
import pytest
from sqlalchemy import func, select

from moladis.app import schemas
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

    port = pg.free_port()
    env = {k: v for k, v in os.environ.items() if not k.startswith("MOLADIS_")}
    env.update(MOLADIS_DATABASE_URL=backend.url, MOLADIS_SECRET_KEY=SECRET, MOLADIS_DATA_DIR=str(tmp_path),
               MOLADIS_WEB_DIST=str(tmp_path / "none"))
    proc = subprocess.Popen([sys.executable, "-m", "moladis.cli", "serve", "--port", str(port), "--workers", "4"],
                            env=env, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    base = f"http://127.0.0.1:{port}"
    try:
        _wait_workers(base, proc)
        workers = _worker_pids(proc.pid)
        assert len(workers) == 4, workers  # four uvicorn worker processes, not one
        cpu_before = {pid: _cpu_s(pid) for pid in workers}
        # All 200 in flight at once: one connection and one thread each, released together.
        start = threading.Barrier(len(requests))

        def send(body: dict) -> httpx.Response:
            start.wait()
            return http.post("/api/throws", json=body)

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
    assert set(codes) <= {200, 201}, [r.text for r in responses if r.status_code not in (200, 201)][:3]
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


def _wait_workers(base: str, proc: subprocess.Popen, timeout_s: float = 90.0) -> None:
    deadline = time.monotonic() + timeout_s
    ok = 0
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise AssertionError(f"server exited with {proc.returncode}: {proc.stdout.read()}")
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

"""The server bench's client CPU column (issue 25 round 4): the same request sent again to
bench.Replay costs the client's work only, so CPU minus client CPU is what the app spent."""

from __future__ import annotations

import time

from fastapi import FastAPI
from fastapi.responses import Response

from moladis.app import bench

BURN_MS = 20.0


def _burning_app() -> FastAPI:
    app = FastAPI()

    @app.get("/burn")
    async def burn() -> Response:  # CPU in the app's own code, on the request's thread
        c0 = time.process_time()
        while (time.process_time() - c0) * 1000 < BURN_MS:
            pass
        return Response(b"x" * 40_000, media_type="application/octet-stream")

    return app


def test_the_client_cpu_is_the_request_without_the_app_and_the_server_cpu_the_rest() -> None:
    with bench.InProcessClient(_burning_app()) as client:
        times = bench._timed(client, "GET", "/burn", {}, 5)
        row = bench._row("test", 1, "burn", "", times, None, "p50")
    # The app burnt BURN_MS on each request: the server column holds it, the client column not.
    assert row["cpu50"] >= BURN_MS
    assert 0.0 < row["client50"] < BURN_MS / 4, row
    assert abs(row["server50"] - (row["cpu50"] - row["client50"])) < BURN_MS / 4, row
    assert row["server50"] >= BURN_MS * 0.9, row


def test_the_replay_answers_with_the_recorded_response() -> None:
    with bench.InProcessClient(_burning_app()) as client:
        res = client.request("GET", "/burn", headers={})
        client.replay.answer = (res.status_code, res.headers, res.content)
        again = client.request("GET", "/burn", headers={}, client=client.replay_client)
    assert (again.status_code, again.content) == (200, b"x" * 40_000)


def test_sync_routes_reuse_the_thread_pools_workers_as_under_uvicorn() -> None:
    """anyio stops its pool's worker threads when its root task ends: with each request a task
    of its own, every sync route started a new thread (issue 25 round 9). In one serving task,
    sequential requests are served by the same worker, as under uvicorn's serve() task."""
    import threading

    app = FastAPI()
    seen: list[threading.Thread] = []

    @app.get("/sync")
    def sync() -> Response:  # a sync route: run in anyio's thread pool
        seen.append(threading.current_thread())
        return Response(b"ok")

    with bench.InProcessClient(app) as client:
        for _ in range(6):
            assert client.request("GET", "/sync", headers={}).status_code == 200
        assert seen[0].is_alive()  # the worker waits for the next request
    assert len(seen) == 6 and threading.current_thread() not in seen
    assert len(set(seen)) == 1, f"expected one worker thread for 6 sequential requests, got {len(set(seen))}"
    # It stops with the serving task; a thread's end is not instant, so it is joined, not counted
    # (counting all threads at once failed once under load: another test's thread ended late).
    seen[0].join(timeout=10)
    assert not seen[0].is_alive(), "the worker should stop with the serving task"


def test_the_table_has_the_client_and_server_columns() -> None:
    row = dict(backend="sqlite", size=1000, case="trend", detail="d", n=3, p50=10.0, p95=12.0, cpu50=9.0, cpu95=11.0,
               client50=2.0, server50=7.0, server95=8.5, target=20.0, metric="p95")
    alone = {**row, "case": "decode + pipeline alone", "client50": None, "target": None}
    text = bench.render([row, alone], "meta", ["start 0.1"], "")
    assert "| client CPU p50 (ms) | server CPU p50 (ms) | server CPU p95 (ms) |" in text
    assert "| decode + pipeline alone | d | 3 | 10.0 | 12.0 | 9.0 | 11.0 | - | 7.0 | 8.5 | - | - |" in text
    assert "| sqlite | 1,000 | trend | d | 3 | 10.0 | 12.0 | 9.0 | 11.0 | 2.0 | 7.0 | 8.5 | p95 <= 20 ms | yes |" in text


def test_the_split_tool_prints_each_case_and_the_upload_phases(capsys) -> None:
    """bench_split.py, the committed source of the thread and phase CPU figures of issue 25
    round 4, on a tiny fresh SQLite database: every case, and phases inside create_throw."""
    import anyio.to_thread

    from moladis.app import bench_split
    from moladis.app.crud import throws

    import gc

    from sqlalchemy.orm import Session
    from starlette.requests import Request

    before = (anyio.to_thread.run_sync, throws.create_throw, throws.decode_and_process, Session.commit, Request.json,
              list(gc.callbacks))
    assert bench_split.main(["--throws-per-athlete", "3", "--n", "2", "--uploads", "1"]) == 0
    assert (anyio.to_thread.run_sync, throws.create_throw, throws.decode_and_process, Session.commit, Request.json,
            list(gc.callbacks)) == before  # undone
    out = capsys.readouterr().out
    for case in ("baseline: read one squad", "trend", "trend, filtered", "squad comparison", "upload + processing"):
        assert f"| {case} | " in out, out
    assert "zlib level 1 |" in out and "ISA-L level 1 |" in out, out
    rows = [line.strip("|").rsplit("|", 2) for line in out.splitlines() if line.startswith("| ")
            and line.count("|") == 4 and "---" not in line and "phase" not in line and "gzip" not in line]
    phases = {k.strip(): float(cpu) for k, cpu, _ in rows}
    # round 11: each timed phase's wall beside its CPU (the GC has none: "-")
    walls = {k.strip(): wall.strip() for k, _, wall in rows}
    assert walls.pop("cyclic GC (any thread, inside the others or not)") == "-", walls
    assert all(float(walls[k]) >= phases[k] - 0.05 for k in walls), (walls, phases)
    assert 0 < phases["decode + pipeline"] < phases["create_throw (the route's crud call)"], phases
    assert 0 < phases["summaries recount"] < phases["store_throw (all of the write)"], phases
    # round 10: the bench's uploads come after its history, so the upload's day is added to
    assert 0 < phases["summaries: the add's reads and writes (inside the recount)"] <= phases["summaries recount"], phases
    # round 8: the write's INSERTs inside store_throw, the parts on the event loop, the GC
    assert 0 < phases["INSERT of the throw and its data"] < phases["store_throw (all of the write)"], phases
    assert phases["JSON parse of the request body (event loop)"] > 0, phases
    assert phases["cyclic GC (any thread, inside the others or not)"] >= 0, phases



def test_the_bench_s_uploads_are_captured_after_its_history_and_apart() -> None:
    """Issue 25 round 10: stamped with the wall clock's now, the uploads landed inside the
    synthetic history (all of 2026) late in December, in days already holding later throws, so
    the bench's upload cost depended on the date it ran (a recount instead of an add)."""
    import datetime as dt

    from moladis.app.models import unix_ms
    from moladis.frames import decode_capture_log

    starts = [decode_capture_log(log).header.start_unix_ms for log in bench.simulated_logs(3)]
    history_end_ms = unix_ms(bench.START + dt.timedelta(days=366))
    assert starts[0] > history_end_ms, f"the first upload is captured at {starts[0]}, inside the history"
    assert [b - a for a, b in zip(starts, starts[1:])] == [bench.UPLOADS_APART_MS] * 2, starts


def test_the_pipeline_split_prints_every_stage_and_restores_what_it_wraps(capsys) -> None:
    """bench_pipeline.py, the committed source of issue 25 round 6's stage figures: every stage
    timed inside the one capture's decode + pipeline, nested stages within their parent, and
    every wrapped function put back."""
    from moladis.app import bench_pipeline
    from moladis.kinematics import clip_constrained, pipeline

    before = (pipeline.detect_stationary, clip_constrained.ConstrainedFit.reconstruct)
    assert bench_pipeline.main(["--captures", "1", "--repeat", "1"]) == 0
    assert (pipeline.detect_stationary, clip_constrained.ConstrainedFit.reconstruct) == before
    out = capsys.readouterr().out
    stages = {k.strip(): float(v) for k, v in (line.strip("|").rsplit("|", 1) for line in out.splitlines()
                                               if line.startswith("| ") and "---" not in line and "stage" not in line)}
    assert set(stages) == {label.strip() for *_, label in bench_pipeline.STAGES}, stages
    whole = stages["pipeline (all of it)"]
    assert stages["frame decode + CRC"] > 0 and whole > 0, stages
    assert 0 < stages["constrained lever arms (1.6)"] < whole, stages  # capture 700 clips: the fit runs
    assert "decode + pipeline, 1 captures x 1" in out, out


def test_the_numpy_ab_switches_the_references_off_and_puts_everything_back_on(capsys, monkeypatch) -> None:
    """bench_pipeline --numpy-ab (issue 25 round 9's same-process figures): both rows printed,
    the numpy references really run in the first (a kernel replaced by one that fails would
    not be reached), and every switch and the decoder are back on afterwards."""
    from moladis.app import bench_pipeline
    from moladis.app.crud import throws
    from moladis.kinematics import clip_smooth, fit_kernels, integration, quaternion

    decode = throws.decode_capture_log
    calls = []
    real = fit_kernels.zupt_velocity
    monkeypatch.setattr(fit_kernels, "zupt_velocity", lambda *a: calls.append(integration.COMPILED) or real(*a))
    assert bench_pipeline.main(["--captures", "1", "--repeat", "1", "--numpy-ab"]) == 0
    assert calls and all(calls), "the compiled zupt ran only with the switch on"
    assert quaternion.COMPILED_ROTATIONS and integration.COMPILED and clip_smooth.COMPILED
    assert throws.decode_capture_log is decode
    out = capsys.readouterr().out
    rows = [line for line in out.splitlines() if line.startswith("| numpy references") or line.startswith("| compiled")]
    assert len(rows) == 2 and float(rows[0].split("|")[2]) > 0 and float(rows[1].split("|")[2]) > 0, out


def test_the_ab_tool_compares_a_tree_with_itself_and_finds_the_same_outputs(capsys) -> None:
    """bench_pipeline_ab.py against this very tree: both rows, outputs checked equal (exit 0)."""
    from pathlib import Path

    import moladis
    from moladis.app import bench_pipeline_ab

    here = Path(moladis.__file__).resolve().parent
    assert bench_pipeline_ab.main(["--base", str(here), "--repeat", "1", "--captures", "1"]) == 0
    out = capsys.readouterr().out
    assert "| ConstrainedFit.reconstruct (same stretch rows and alternatives) | 1 x 3 |" in out, out
    assert "| decode_capture_log (same samples) | 1 x 3 |" in out, out


def test_the_trend_sizes_tool_prints_both_cases_for_each_size(capsys) -> None:
    """bench_trend_sizes.py, the committed source of round 8's per_throw/per_day lengths."""
    from moladis.app import bench_trend_sizes

    assert bench_trend_sizes.main(["4"]) == 0
    rows = [line for line in capsys.readouterr().out.splitlines() if line.startswith("| 4 |")]
    assert [r.split("|")[2].strip() for r in rows] == ["trend", "trend, filtered"], rows
    unfiltered = rows[0].split("|")
    assert unfiltered[3].strip() == "4-4", rows  # 4 throws each, all listed: below the cap


def test_two_sizes_are_timed_interleaved_one_request_to_each_in_turn() -> None:
    """The flatness check compares two sizes; timed one after the other, a drift of the shared
    machine between them read as growth (issue 25 round 11). Each round sends one request to
    every stand, the order reversed every other round, and each stand keeps its own times."""
    seen: list[str] = []

    def recording(tag: str) -> FastAPI:
        app = FastAPI()

        @app.get("/r/{i}")
        def r(i: int) -> Response:
            seen.append(f"{tag}{i}")
            return Response(tag.encode())

        return app

    with bench.InProcessClient(recording("a")) as a, bench.InProcessClient(recording("b")) as b:
        times = bench._timed_interleaved([(a, {}), (b, {})], "GET", lambda i: f"/r/{i}", 4)
    assert seen == ["a0", "b0", "b1", "a1", "a2", "b2", "b3", "a3"]
    assert [len(t) for t in times] == [4, 4]
    assert all(len(bench.CPU[id(t)]) == 4 and len(bench.CLIENT[id(t)]) == 4 for t in times)

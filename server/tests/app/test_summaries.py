"""Per-athlete summaries (issue 25): kept in the transaction of every write, equal to a rebuild
from the throws after any mix of writes, and under concurrent uploads on both databases."""

from __future__ import annotations

import datetime as dt
import threading
import uuid

import numpy as np
import pytest
from sqlalchemy import func, select

from moladis.app import schemas
from moladis.app.crud.summaries import HIST_BIN_MPS, hist_quantiles, merge_hist, read_all, rebuild, throw_cells
from moladis.app.crud.throws import create_throw
from moladis.app.models import AthleteDaySummary, AthleteSummary, Throw
from moladis.frames import decode_capture_log, encode_capture_log

from .helpers import add_metric_rows, upload_body

DAY0 = dt.datetime(2026, 9, 1, 17, 0, tzinfo=dt.UTC)


def assert_summaries_equal_a_rebuild(backend) -> tuple[list[dict], ...]:  # noqa: ANN001
    """The summaries as the writes left them, then recounted from the throws: the same rows."""
    with backend.engine.begin() as conn:
        kept = read_all(conn)
        rebuild(conn)
        fresh = read_all(conn)
    # day, month, all-time cells, per-day totals
    assert [len(rows) for rows in kept] == [len(rows) for rows in fresh]
    assert kept[1], "no month cells were kept"
    assert kept[3], "no per-day totals were kept"
    for incremental, rebuilt in zip(sum(kept, []), sum(fresh, []), strict=True):
        assert incremental == rebuilt
    assert_totals_add_up_the_day_cells(kept[0], kept[3])
    return kept


def assert_totals_add_up_the_day_cells(day_cells: list[dict], totals: list[dict]) -> None:
    """Each per-day total is its day's cells under its filter, added up here independently."""
    expected: dict[tuple, list] = {}
    for c in day_cells:
        for grams in (0, c["implement_g"]):
            for measured_only in (False, True):
                if measured_only and c["source"] not in ("imu", "highg"):
                    continue
                n, total, best = expected.get((c["athlete_id"], grams, measured_only, c["day"]), (0, 0.0, -1.0))
                expected[(c["athlete_id"], grams, measured_only, c["day"])] = (
                    n + c["throw_count"], total + c["speed_sum_mps"], max(best, c["best_mps"]))
    got = {(t["athlete_id"], t["implement_g"], bool(t["measured_only"]), t["day"]):
           (t["throw_count"], t["speed_sum_mps"], t["best_mps"]) for t in totals}
    assert got.keys() == expected.keys()
    for key, (n, total, best) in expected.items():
        assert got[key][0] == n and got[key][2] == best and got[key][1] == pytest.approx(total, rel=1e-12), key


def _logs(base: bytes, n: int, *, first_ms: int) -> list[bytes]:
    session = decode_capture_log(base)
    out = []
    for i in range(n):
        session.header.capture_id = 500 + i
        session.header.start_unix_ms = first_ms + i * 90_000  # the same day, 1.5 min apart
        out.append(encode_capture_log(session))
    return out


def test_every_kind_of_write_keeps_the_summaries_equal_to_a_rebuild(client, world, backend, simulated):
    coach = world.user("coach")
    squad = world.squad(coach)
    ana, bea = world.athlete(squad, "Ana"), world.athlete(squad, "Bea")
    ids = add_metric_rows(world.db, ana, [(DAY0 + dt.timedelta(days=d % 5, minutes=d), 1.0 if d % 3 else 0.75,
                                           15.0 + 0.37 * d) for d in range(12)])
    up = [client.post("/api/throws", json=upload_body(a.id, log, implement_kg=kg), headers=coach.headers)
          for a, log, kg in ((ana, simulated[1], 1.0), (bea, simulated[2], 2.0), (ana, simulated[3], 1.0))]
    assert [r.status_code for r in up] == [201, 201, 201], [r.text for r in up]
    assert_summaries_equal_a_rebuild(backend)
    h = coach.headers
    # edit: implement, date, move to another athlete; tags only
    assert client.patch(f"/api/throws/{ids[0]}", json={"implement_kg": 2.0}, headers=h).status_code == 200
    assert client.patch(f"/api/throws/{ids[1]}", json={"athlete_id": bea.id}, headers=h).status_code == 200
    assert client.patch(f"/api/throws/{ids[2]}", json={"tags": ["wind"]}, headers=h).status_code == 200
    # delete the best throw of a cell, and "undo" it the way the app can: upload the capture again
    best = up[0].json()
    assert client.delete(f"/api/throws/{best['id']}", headers=h).status_code == 204
    assert_summaries_equal_a_rebuild(backend)
    again = client.post("/api/throws", json=upload_body(ana.id, simulated[1], implement_kg=1.0, id=best["id"]),
                        headers=h)
    assert again.status_code == 201, again.text
    # reprocess (the stored raw samples through the pipeline again), after the stored result was
    # changed so that the reprocess changes it back
    with backend.session() as db:
        db.get(Throw, uuid.UUID(up[2].json()["id"])).peak_speed_mps = 5.0
        db.commit()
    for throw in (up[1].json(), up[2].json()):
        res = client.post(f"/api/throws/{throw['id']}/reprocess", headers=h)
        assert res.status_code == 200 and res.json()["peak_speed_mps"] == throw["peak_speed_mps"]
    # a throw changed straight through the ORM (as a maintenance script would)
    with backend.session() as db:
        throw = db.get(Throw, ids[3])
        throw.peak_speed_mps, throw.peak_speed_reconstructed, throw.accel_source = 30.5, False, "highg"
        db.delete(db.get(Throw, ids[4]))
        # moved across month ends: out of September into August, and into October
        db.get(Throw, ids[5]).captured_at = DAY0 - dt.timedelta(days=3)
        db.get(Throw, ids[6]).captured_at = DAY0 + dt.timedelta(days=31)
        db.commit()
    day, month, all_time, _ = assert_summaries_equal_a_rebuild(backend)
    assert {679, 680, 681} <= {r["month"] for r in month}  # 2026-08, -09, -10 (months since 1970-01)
    assert sum(r["throw_count"] for r in month) == sum(r["throw_count"] for r in day)
    # ... and the rows say what the throws say
    with backend.session() as db:
        assert sum(r["throw_count"] for r in all_time) == db.scalar(select(func.count(Throw.id)))
        assert sum(r["throw_count"] for r in day) == db.scalar(select(func.count(Throw.id)))
        top = max(all_time, key=lambda r: r["best_mps"])
        assert (top["athlete_id"], top["best_mps"], top["source"], top["best_throw_id"]) == (ana.id, 30.5, "highg", ids[3])
    trends = client.get(f"/api/athletes/{ana.id}/trends", headers=h).json()
    assert trends["personal_best"]["throw_id"] == str(ids[3]) and trends["personal_best"]["accel_source"] == "highg"


def test_deleting_an_athlete_takes_its_summaries(client, world, backend):
    coach = world.user("coach")
    squad = world.squad(coach)
    ana = world.athlete(squad, "Ana")
    add_metric_rows(world.db, ana, [(DAY0, 1.0, 17.0)])
    with backend.session() as db:
        assert db.scalar(select(func.count()).select_from(AthleteSummary)) == 1
    assert client.delete(f"/api/athletes/{ana.id}", headers=coach.headers).status_code == 204
    with backend.session() as db:
        assert db.scalar(select(func.count()).select_from(AthleteSummary)) == 0
        assert db.scalar(select(func.count()).select_from(AthleteDaySummary)) == 0


def test_concurrent_uploads_to_one_athlete_and_day_lose_no_throw(backend, world, simulated):
    """Eight uploads at once into the same summary cells. Without the athlete lock, PostgreSQL's
    READ COMMITTED lets each writer recount without the others' throws (lost updates)."""
    coach = world.user("coach")
    athlete = world.athlete(world.squad(coach), "Ana")
    logs = _logs(simulated[1], 8, first_ms=1_780_000_000_000)
    barrier = threading.Barrier(len(logs))
    errors: list[BaseException] = []

    def upload(log: bytes) -> None:
        try:
            with backend.session() as db:
                user = db.get(type(coach.user), coach.id)
                payload = schemas.ThrowCreate(**upload_body(athlete.id, log, implement_kg=1.0))
                barrier.wait()
                create_throw(db, user=user, payload=payload)
        except BaseException as exc:  # noqa: BLE001 - reported by the assertion below
            errors.append(exc)

    threads = [threading.Thread(target=upload, args=(log,)) for log in logs]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    _, _, all_time, _ = assert_summaries_equal_a_rebuild(backend)
    assert sum(r["throw_count"] for r in all_time) == len(logs)


def test_histogram_quartiles_are_within_one_bin_of_numpy():
    rng = np.random.default_rng(3)
    speeds = rng.normal(19, 1.2, 2000)
    rows = [(f"{i:032x}", 1_780_000_000_000 + int(i) * 3_600_000, 1.0, float(v), None, None, False, "imu")
            for i, v in enumerate(speeds)]
    cells = list(throw_cells(rows).values())
    got = hist_quantiles(merge_hist(cells), (0.1, 0.25, 0.5, 0.75, 0.9), n=len(speeds), lo=speeds.min(),
                         hi=speeds.max())
    want = np.quantile(speeds, [0.1, 0.25, 0.5, 0.75, 0.9])
    assert np.max(np.abs(np.array(got) - want)) <= HIST_BIN_MPS
    assert sum(c["throw_count"] for c in cells) == 2000


@pytest.mark.parametrize("backend", ["sqlite"], indirect=True)
def test_the_rebuild_command_recounts_a_bulk_load(backend, world, monkeypatch):
    """A load that passes the ORM by leaves the summaries behind; `moladis summaries rebuild`
    puts them right."""
    from moladis.app.crud import summaries

    coach = world.user("coach")
    ana = world.athlete(world.squad(coach), "Ana")
    add_metric_rows(world.db, ana, [(DAY0, 1.0, 17.0)])
    with backend.engine.begin() as conn:
        conn.execute(Throw.__table__.update().values(peak_speed_mps=18.5))  # Core: no hook
    with backend.session() as db:
        assert db.scalar(select(AthleteSummary.best_mps)) == 17.0
    monkeypatch.setenv("MOLADIS_DATABASE_URL", backend.url)
    monkeypatch.setenv("MOLADIS_SECRET_KEY", "x" * 32)
    from moladis.app.core import config

    if hasattr(config.get_settings, "cache_clear"):
        config.get_settings.cache_clear()
    assert summaries.cmd_rebuild(None) == 0
    with backend.session() as db:
        assert db.scalar(select(AthleteSummary.best_mps)) == 18.5


def _spy_added(monkeypatch) -> list[bool]:  # noqa: ANN001
    """What each upload's day did: True added without a recount, False recounted."""
    from moladis.app.crud import summaries

    seen: list[bool] = []
    original = summaries._add_throw

    def spy(*args):  # noqa: ANN002, ANN202
        done = original(*args)
        seen.append(done)
        return done

    monkeypatch.setattr(summaries, "_add_throw", spy)
    return seen


def test_uploads_in_and_out_of_order_are_added_or_recounted_and_equal_a_rebuild(backend, world, monkeypatch):
    """One throw per transaction, as an upload writes it: in time order each is added to its day,
    month and all-time cells without a recount; earlier than the cell's last throw, or at the
    same millisecond, the day is recounted. After every write the summaries equal a rebuild."""
    coach = world.user("coach")
    ana = world.athlete(world.squad(coach), "Ana")
    seen = _spy_added(monkeypatch)
    minute = dt.timedelta(minutes=1)
    writes = [  # (when, implement kg, speed m/s, added without a recount?)
        (DAY0, 1.0, 20.0, True),  # a new cell (day, month, all time)
        (DAY0 + 2 * minute, 1.0, 19.5, True),  # last in its cell: a smaller speed, the min moves
        (DAY0 + minute, 1.0, 21.0, False),  # earlier than the cell's last throw: recounted
        (DAY0 + 3 * minute, 1.0, 21.0, True),  # ties the best: the earlier one stays the best
        (DAY0 + 3 * minute, 1.0, 18.0, False),  # the same millisecond: the ids decide, recounted
        (DAY0 + 4 * minute, 1.0, 14.37, True),  # a histogram bin far below the cell's first
        (DAY0 + 5 * minute, 1.0, 25.01, True),  # ... and far above its last: the best moves
        (DAY0 + 6 * minute, 2.0, 22.0, True),  # another implement: a new cell, same day totals
        (DAY0 + dt.timedelta(days=1), 1.0, 19.0, True),  # another day of the same month
        (DAY0 + dt.timedelta(days=40), 1.0, 23.3, True),  # another month
        (DAY0 + dt.timedelta(days=2), 1.0, 24.0, True),  # earlier month-wise, but last in its own day
        (DAY0 + dt.timedelta(days=1, minutes=-1), 1.0, 26.0, False),  # before day 1's only throw
        (DAY0 + 7 * minute, 1.0, -1.0, True),  # not counted (no speed below 0): no cell moves
    ]
    for when, kg, speed, added in writes:
        add_metric_rows(world.db, ana, [(when, kg, speed)])
        assert seen[-1] is added, (when, speed)
        assert_summaries_equal_a_rebuild(backend)
    assert len(seen) == len(writes)
    # two throws in one transaction: their day is recounted
    add_metric_rows(world.db, ana, [(DAY0 + 8 * minute, 1.0, 17.0), (DAY0 + 9 * minute, 1.0, 17.5)])
    assert len(seen) == len(writes)
    _, month, all_time, _ = assert_summaries_equal_a_rebuild(backend)
    assert sum(r["throw_count"] for r in all_time) == len(writes) + 1  # every one but the uncounted
    assert max(r["best_mps"] for r in all_time) == 26.0


def test_concurrent_in_order_and_out_of_order_uploads_equal_a_rebuild(backend, world, simulated, monkeypatch):
    """Uploads at once into one athlete's day, some later and some earlier than what is stored:
    whichever commits first, each is added (under the athlete lock) or recounted, never lost."""
    coach = world.user("coach")
    athlete = world.athlete(world.squad(coach), "Ana")
    seen = _spy_added(monkeypatch)
    first_ms = 1_780_000_000_000
    stored = _logs(simulated[2], 1, first_ms=first_ms + 30 * 90_000)
    with backend.session() as db:
        create_throw(db, user=db.get(type(coach.user), coach.id),
                     payload=schemas.ThrowCreate(**upload_body(athlete.id, stored[0], implement_kg=1.0)))
    logs = [log for seed in (1, 3) for log in _logs(simulated[seed], 4, first_ms=first_ms + (seed - 1) * 20 * 90_000)]
    barrier = threading.Barrier(len(logs))
    errors: list[BaseException] = []

    def upload(log: bytes) -> None:
        try:
            with backend.session() as db:
                user = db.get(type(coach.user), coach.id)
                payload = schemas.ThrowCreate(**upload_body(athlete.id, log, implement_kg=1.0))
                barrier.wait()
                create_throw(db, user=user, payload=payload)
        except BaseException as exc:  # noqa: BLE001 - reported by the assertion below
            errors.append(exc)

    threads = [threading.Thread(target=upload, args=(log,)) for log in logs]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    assert len(seen) == len(logs) + 1 and seen[0] is True
    assert False in seen  # the throws earlier than the stored one were recounted
    _, _, all_time, _ = assert_summaries_equal_a_rebuild(backend)
    assert sum(r["throw_count"] for r in all_time) == len(logs) + 1


def test_what_counts_is_decided_alike_for_an_added_throw_and_a_recount(backend, world, monkeypatch):
    """counted() is COUNTED in Python: at its edges (0 m/s and the bound, simulated, unverified
    and not included) an added throw moves the cells exactly as a recount from the throws does."""
    from moladis.app.crud.bounds import MAX_SPEED_MPS
    from .helpers import new_throw_id

    coach = world.user("coach")
    ana = world.athlete(world.squad(coach), "Ana")
    seen = _spy_added(monkeypatch)
    cases = [dict(peak_speed_mps=0.0), dict(peak_speed_mps=MAX_SPEED_MPS), dict(peak_speed_mps=MAX_SPEED_MPS + 0.01),
             dict(peak_speed_mps=20.0, simulated=True), dict(peak_speed_mps=21.0, verification="unsigned",
                                                            include_unverified=False),
             dict(peak_speed_mps=22.0, verification="verified", include_unverified=False)]
    for i, columns in enumerate(cases):
        with backend.session() as db:
            db.add(Throw(id=new_throw_id(), athlete_id=ana.id, captured_at=DAY0 + dt.timedelta(minutes=i),
                         implement_kg=1.0, flags=[], **columns))
            db.commit()
        assert seen[-1] is True, columns
        _, _, all_time, _ = assert_summaries_equal_a_rebuild(backend)
    assert [r["throw_count"] for r in all_time] == [3]  # 0 m/s, the bound, verified

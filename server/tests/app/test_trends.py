"""Trends per athlete and squad comparison, checked against plain-Python references."""

from __future__ import annotations

import datetime as dt
import statistics

import numpy as np
import pytest

from moladis.app import schemas
from moladis.app.crud.stats import rolling_max
from moladis.app.crud.summaries import HIST_BIN_MPS

from .helpers import add_metric_rows

DAY0 = dt.datetime(2026, 9, 1, 17, 0, tzinfo=dt.UTC)


def at(day: int, minute: int = 0) -> dt.datetime:
    return DAY0 + dt.timedelta(days=day, minutes=minute)


# Rows stored before moladis-1.5 (add_metric_rows writes no interval) serve it as null.
NO_INTERVAL = {"peak_speed_low_mps": None, "peak_speed_high_mps": None, "peak_speed_reconstructed": None,
               "accel_source": None}


@pytest.fixture
def ana(world):  # noqa: ANN201
    coach = world.user("coach")
    squad = world.squad(coach, "Throwers")
    athlete = world.athlete(squad, "Ana")
    rows = [(at(0, 0), 1.0, 15.0), (at(0, 5), 1.0, 16.5), (at(0, 9), 0.75, 17.2),
            (at(2, 0), 1.0, 16.0), (at(2, 3), 1.0, 18.1), (at(5, 0), 1.0, 17.0), (at(5, 1), 0.75, 17.9)]
    ids = add_metric_rows(world.db, athlete, rows)
    return coach, squad, athlete, rows, ids


def test_rolling_max_matches_a_plain_loop():
    rng = np.random.default_rng(7)
    values = rng.normal(18, 2, 200)
    for n in (1, 3, 10, 250):
        expected = [max(values[max(0, i - n + 1): i + 1]) for i in range(len(values))]
        assert rolling_max(values, n).tolist() == expected


def test_trends_per_throw_day_best_rolling_and_implement(client, ana):
    coach, _, athlete, rows, ids = ana
    res = client.get(f"/api/athletes/{athlete.id}/trends?rolling_n=3", headers=coach.headers)
    assert res.status_code == 200
    t = res.json()
    schemas.AthleteTrends.model_validate(t)  # the documented shape
    assert t["count"] == 7
    assert [p["peak_speed_mps"] for p in t["per_throw"]] == [r[2] for r in rows]
    assert t["personal_best"] == {"throw_id": str(ids[4]), "captured_at": "2026-09-03T17:03:00Z",
                                  "implement_kg": 1.0, "peak_speed_mps": 18.1,
                                  # rows stored before moladis-1.5 have no interval yet
                                  "peak_speed_low_mps": None, "peak_speed_high_mps": None,
                                  "peak_speed_reconstructed": None, "accel_source": None}
    assert t["per_day"] == [
        {"date": "2026-09-01", "count": 3, "best_peak_speed_mps": 17.2, "mean_peak_speed_mps": pytest.approx(16.2333333)},
        {"date": "2026-09-03", "count": 2, "best_peak_speed_mps": 18.1, "mean_peak_speed_mps": pytest.approx(17.05)},
        {"date": "2026-09-06", "count": 2, "best_peak_speed_mps": 17.9, "mean_peak_speed_mps": pytest.approx(17.45)},
    ]
    assert t["rolling_best_mps"] == [15.0, 16.5, 17.2, 17.2, 18.1, 18.1, 18.1]
    # Per implement: each best is its throw (a link), none measured yet (no interval stored).
    assert t["by_implement"] == [
        {"implement_kg": 0.75, "count": 2, "best_peak_speed_mps": 17.9, "mean_peak_speed_mps": pytest.approx(17.55),
         "measured_count": 0, "reconstructed_count": 0, "best_measured": None,
         "best": {"throw_id": str(ids[6]), "captured_at": "2026-09-06T17:01:00Z", "implement_kg": 0.75,
                  "peak_speed_mps": 17.9, **NO_INTERVAL}},
        {"implement_kg": 1.0, "count": 5, "best_peak_speed_mps": 18.1, "mean_peak_speed_mps": pytest.approx(16.52),
         "measured_count": 0, "reconstructed_count": 0, "best_measured": None,
         "best": t["personal_best"]},
    ]


def test_trend_filters_by_date_range_and_implement(client, ana):
    coach, _, athlete, _, _ = ana
    url = f"/api/athletes/{athlete.id}/trends"
    t = client.get(f"{url}?date_from=2026-09-02&date_to=2026-09-03", headers=coach.headers).json()
    assert [p["peak_speed_mps"] for p in t["per_throw"]] == [16.0, 18.1]
    t = client.get(f"{url}?implement_kg=0.75", headers=coach.headers).json()
    assert [p["peak_speed_mps"] for p in t["per_throw"]] == [17.2, 17.9]
    t = client.get(f"{url}?date_from=2027-01-01", headers=coach.headers).json()
    assert t["count"] == 0 and t["personal_best"] is None and t["per_day"] == []
    bad = client.get(f"{url}?date_from=yesterday", headers=coach.headers)
    assert bad.status_code == 422 and bad.json()["detail"].startswith("Invalid request: date_from:")


def test_squad_comparison_distribution_slope_and_leaderboard(client, world, ana):
    coach, squad, athlete, rows, ids = ana
    bea = world.athlete(squad, "Bea")
    bea_rows = [(at(d), 1.0, 14.0 + 0.5 * d) for d in range(6)]  # exactly +0.5 m/s per day
    bea_ids = add_metric_rows(world.db, bea, bea_rows)
    world.athlete(squad, "Cy")  # no throws yet
    res = client.get(f"/api/squads/{squad.id}/comparison", headers=coach.headers)
    assert res.status_code == 200
    cmp = res.json()
    schemas.SquadComparison.model_validate(cmp)
    by_name = {a["name"]: a for a in cmp["athletes"]}
    speeds = [r[2] for r in rows]
    q1, med, q3 = statistics.quantiles(speeds, n=4, method="inclusive")
    a = by_name["Ana"]
    assert a["count"] == 7 and a["best_peak_speed_mps"] == 18.1 and a["min_peak_speed_mps"] == 15.0
    # Quartiles come from the summaries' speed histograms: within one bin of the exact ones.
    assert a["p25_peak_speed_mps"] == pytest.approx(q1, abs=HIST_BIN_MPS)
    assert a["median_peak_speed_mps"] == pytest.approx(med, abs=HIST_BIN_MPS)
    assert a["p75_peak_speed_mps"] == pytest.approx(q3, abs=HIST_BIN_MPS)
    days = [(r[0] - rows[0][0]).total_seconds() / 86400 for r in rows]
    assert a["trend_slope_mps_per_day"] == pytest.approx(statistics.linear_regression(days, speeds).slope)
    assert by_name["Bea"]["trend_slope_mps_per_day"] == pytest.approx(0.5)
    assert by_name["Cy"]["count"] == 0 and by_name["Cy"]["best_peak_speed_mps"] is None
    assert cmp["leaderboard"] == [
        {"rank": 1, "athlete_id": athlete.id, "name": "Ana", "best_peak_speed_mps": 18.1, "best_throw_id": str(ids[4]), **NO_INTERVAL},
        {"rank": 2, "athlete_id": bea.id, "name": "Bea", "best_peak_speed_mps": 16.5, "best_throw_id": str(bea_ids[5]), **NO_INTERVAL},
    ]


def test_squad_comparison_filters(client, world, ana):
    coach, squad, _, _, _ = ana
    cmp = client.get(f"/api/squads/{squad.id}/comparison?implement_kg=0.75", headers=coach.headers).json()
    assert cmp["athletes"][0]["count"] == 2 and cmp["leaderboard"][0]["best_peak_speed_mps"] == 17.9
    cmp = client.get(f"/api/squads/{squad.id}/comparison?date_to=2026-09-01", headers=coach.headers).json()
    assert cmp["athletes"][0]["count"] == 3
    # One day of throws has no slope.
    assert cmp["athletes"][0]["trend_slope_mps_per_day"] is None


def test_squad_statistics_match_numpy_on_interleaved_random_throws(client, world):
    coach = world.user("coach")
    squad = world.squad(coach)
    athletes = [world.athlete(squad, f"A{i}") for i in range(3)]
    rng = np.random.default_rng(11)
    expected: dict[int, list[tuple[float, float]]] = {a.id: [] for a in athletes}
    for k in range(300):  # interleaved, out of time order: storage order must not matter
        a = athletes[k % 3]
        day = float(rng.uniform(0, 90))
        speed = float(20 + 0.03 * day + rng.normal(0, 0.5))
        add_metric_rows(world.db, a, [(DAY0 + dt.timedelta(days=day), 1.0, speed)])
        expected[a.id].append((round(day * 86_400_000) / 86_400_000, speed))
    cmp = client.get(f"/api/squads/{squad.id}/comparison", headers=coach.headers).json()
    for row in cmp["athletes"]:
        days, speeds = map(np.array, zip(*expected[row["athlete_id"]], strict=True))
        assert row["count"] == 100
        assert row["median_peak_speed_mps"] == pytest.approx(float(np.median(speeds)), abs=HIST_BIN_MPS)
        assert row["p25_peak_speed_mps"] == pytest.approx(float(np.quantile(speeds, 0.25)), abs=HIST_BIN_MPS)
        assert row["mean_peak_speed_mps"] == pytest.approx(float(np.mean(speeds)), rel=1e-12)
        assert row["min_peak_speed_mps"] == min(speeds)
        assert row["trend_slope_mps_per_day"] == pytest.approx(float(np.polyfit(days, speeds, 1)[0]), rel=1e-6)
        assert row["best_peak_speed_mps"] == max(speeds)  # exact: the best throw is found by value
    assert len(cmp["leaderboard"]) == 3


def _mark(db, throw_ids, *, reconstructed: bool, source: str) -> None:  # noqa: ANN001
    from moladis.app.models import Throw

    for throw_id in throw_ids:
        throw = db.get(Throw, throw_id)
        throw.peak_speed_reconstructed, throw.accel_source = reconstructed, source
    db.commit()


def test_measured_only_filters_trends_and_leaderboard(client, world, ana):
    """Issue 14: a coach can keep only throws whose peak was measured (the add-on, or no clip)."""
    coach, squad, athlete, rows, ids = ana
    # Ana: her 18.1 m/s best was reconstructed; 17.2 and 17.9 were measured by the add-on.
    _mark(world.db, [ids[4], ids[0]], reconstructed=True, source="imu")
    _mark(world.db, [ids[2], ids[6]], reconstructed=False, source="highg")
    _mark(world.db, [ids[1]], reconstructed=False, source="imu")  # never clipped
    # ids[3], ids[5] not reprocessed yet (NULL): not known to be measured, left out
    bea = world.athlete(squad, "Bea")
    bea_ids = add_metric_rows(world.db, bea, [(at(1), 1.0, 17.5), (at(2), 1.0, 19.0)])
    _mark(world.db, [bea_ids[0]], reconstructed=False, source="highg")
    _mark(world.db, [bea_ids[1]], reconstructed=True, source="imu")

    url = f"/api/athletes/{athlete.id}/trends"
    every = client.get(url, headers=coach.headers).json()
    assert every["count"] == 7 and every["personal_best"]["peak_speed_mps"] == 18.1
    measured = client.get(f"{url}?measured_only=true", headers=coach.headers).json()
    assert [p["peak_speed_mps"] for p in measured["per_throw"]] == [16.5, 17.2, 17.9]
    assert [p["accel_source"] for p in measured["per_throw"]] == ["imu", "highg", "highg"]
    assert measured["personal_best"]["peak_speed_mps"] == 17.9
    assert measured["personal_best"]["accel_source"] == "highg"

    board = client.get(f"/api/squads/{squad.id}/comparison?measured_only=true", headers=coach.headers).json()
    schemas.SquadComparison.model_validate(board)
    assert [(e["name"], e["best_peak_speed_mps"], e["best_throw_id"], e["accel_source"]) for e in board["leaderboard"]] == [
        ("Ana", 17.9, str(ids[6]), "highg"), ("Bea", 17.5, str(bea_ids[0]), "highg")]
    full = client.get(f"/api/squads/{squad.id}/comparison", headers=coach.headers).json()
    assert [(e["name"], e["best_peak_speed_mps"], e["peak_speed_reconstructed"]) for e in full["leaderboard"]] == [
        ("Bea", 19.0, True), ("Ana", 18.1, True)]
    bad = client.get(f"{url}?measured_only=maybe", headers=coach.headers)
    assert bad.status_code == 422 and "measured_only" in bad.json()["detail"]


@pytest.mark.parametrize("date_from, date_to", [
    ("2026-10-01", "2026-10-31"),  # one whole month: month cells alone
    ("2026-09-13", "2026-11-08"),  # partial months at both ends around a whole one
    ("2026-10-05", "2026-10-20"),  # inside one month: day cells alone
    (None, "2026-10-14"),  # open start
    ("2026-09-30", None),  # open end, starting on a month's last day
    ("2026-09-01", "2026-11-30"),  # whole months from the first throw on
])
def test_date_ranged_board_and_bests_match_numpy_over_the_throws_in_range(client, world, date_from, date_to):
    """Whole months come from the month cells and the ends from the day cells (crud/stats
    range_parts); every split must give what the throws in the range give."""
    coach = world.user("coach")
    squad = world.squad(coach)
    athletes = [world.athlete(squad, f"A{i}") for i in range(2)]
    rng = np.random.default_rng(25)
    thrown: dict[int, list[tuple[dt.datetime, float, float]]] = {a.id: [] for a in athletes}
    for k in range(240):
        a = athletes[k % 2]
        when = DAY0 + dt.timedelta(days=float(rng.uniform(0, 91)))  # 2026-09-01 .. 11-30
        kg, speed = (1.0, 0.75)[k % 3 == 0], float(20 + rng.normal(0, 0.8))
        add_metric_rows(world.db, a, [(when, kg, speed)])
        thrown[a.id].append((when, kg, speed))
    lo = dt.date.fromisoformat(date_from) if date_from else dt.date.min
    hi = dt.date.fromisoformat(date_to) if date_to else dt.date.max
    query = "&".join(f"{k}={v}" for k, v in (("date_from", date_from), ("date_to", date_to)) if v)
    cmp = client.get(f"/api/squads/{squad.id}/comparison?{query}", headers=coach.headers).json()
    for row in cmp["athletes"]:
        in_range = [(w, kg, v) for w, kg, v in thrown[row["athlete_id"]] if lo <= w.date() <= hi]
        speeds = np.array([v for _, _, v in in_range])
        assert row["count"] == len(in_range) > 0, (row, date_from, date_to)
        assert row["best_peak_speed_mps"] == speeds.max() and row["min_peak_speed_mps"] == speeds.min()
        assert row["mean_peak_speed_mps"] == pytest.approx(float(speeds.mean()), rel=1e-12)
        assert row["median_peak_speed_mps"] == pytest.approx(float(np.median(speeds)), abs=HIST_BIN_MPS)
        trends = client.get(f"/api/athletes/{row['athlete_id']}/trends?{query}", headers=coach.headers).json()
        assert trends["count"] == len(in_range)
        assert trends["personal_best"]["peak_speed_mps"] == speeds.max()
        for entry in trends["by_implement"]:
            of_kg = [v for _, kg, v in in_range if kg == entry["implement_kg"]]
            assert (entry["count"], entry["best_peak_speed_mps"]) == (len(of_kg), max(of_kg))
            assert entry["mean_peak_speed_mps"] == pytest.approx(float(np.mean(of_kg)), rel=1e-12)

"""CSV exports, plotly figure JSON and the self-contained HTML report."""

from __future__ import annotations

import csv
import io

import pytest

from .helpers import upload_body


@pytest.fixture
def uploaded(client, world, simulated):  # noqa: ANN201
    coach = world.user("coach")
    squad = world.squad(coach, "Throwers")
    athlete = world.athlete(squad, "Ana <b>")
    throws = [client.post("/api/throws", json=upload_body(athlete.id, simulated[s], implement_kg=kg),
                          headers=coach.headers).json() for s, kg in ((1, 1.0), (2, 1.0), (3, 0.75))]
    return coach, squad, athlete, throws


def test_throw_csv_has_one_row_per_sample(client, uploaded):
    coach, _, _, throws = uploaded
    res = client.get(f"/api/throws/{throws[0]['id']}/export.csv", headers=coach.headers)
    assert res.status_code == 200 and res.headers["content-type"].startswith("text/csv")
    rows = list(csv.reader(io.StringIO(res.text)))
    assert rows[0] == ["time_s", "x_m", "y_m", "z_m", "vx_mps", "vy_mps", "vz_mps", "speed_mps"]
    assert len(rows) == 1 + throws[0]["sample_count"]
    assert max(float(r[7]) for r in rows[1:]) == pytest.approx(throws[0]["peak_speed_mps"], rel=1e-5)


def test_athlete_history_csv(client, uploaded):
    coach, _, athlete, throws = uploaded
    res = client.get(f"/api/athletes/{athlete.id}/throws.csv", headers=coach.headers)
    rows = list(csv.DictReader(io.StringIO(res.text)))
    ordered = sorted(throws, key=lambda t: t["captured_at"])
    assert [r["throw_id"] for r in rows] == [t["id"] for t in ordered]
    assert [float(r["peak_speed_mps"]) for r in rows] == pytest.approx([t["peak_speed_mps"] for t in ordered], rel=1e-5)
    res = client.get(f"/api/athletes/{athlete.id}/throws.csv?implement_kg=0.75", headers=coach.headers)
    assert len(list(csv.DictReader(io.StringIO(res.text)))) == 1


def test_figures_are_plotly_json(client, uploaded):
    coach, squad, athlete, throws = uploaded
    speed = client.get(f"/api/throws/{throws[0]['id']}/figures/speed", headers=coach.headers).json()
    assert speed["data"][0]["type"] == "scatter" and "layout" in speed
    assert "bdata" not in str(speed)  # plain lists, not base64 typed arrays
    assert max(speed["data"][0]["y"]) == pytest.approx(throws[0]["peak_speed_mps"], abs=1e-4)
    trend = client.get(f"/api/athletes/{athlete.id}/figures/trend", headers=coach.headers).json()
    traces = {t["name"]: t for t in trend["data"]}
    # Measured and reconstructed throws are separate traces, split as the stored throws say.
    per_throw = client.get(f"/api/athletes/{athlete.id}/trends", headers=coach.headers).json()["per_throw"]
    recon = sorted(p["peak_speed_mps"] for p in per_throw if p["peak_speed_reconstructed"])
    measured = sorted(p["peak_speed_mps"] for p in per_throw if not p["peak_speed_reconstructed"])
    assert sorted(traces.get("throw (reconstructed)", {"y": []})["y"]) == pytest.approx(recon)
    assert sorted(traces.get("throw", {"y": []})["y"]) == pytest.approx(measured)
    assert len(recon) + len(measured) == 3
    if recon:  # their interval drawn as error bars
        bars = traces["throw (reconstructed)"]["error_y"]
        assert len(bars["array"]) == len(recon) and all(v >= 0 for v in bars["array"] + bars["arrayminus"])
    assert {"best of the day", "best of last 10"} <= traces.keys()
    pb = traces.get("personal best") or traces["personal best (reconstructed)"]
    assert pb["y"] == [pytest.approx(max(t["peak_speed_mps"] for t in throws))]
    kg = client.get(f"/api/athletes/{athlete.id}/figures/implements", headers=coach.headers).json()
    assert kg["data"][0]["x"] == ["0.75 kg", "1 kg"]
    box = client.get(f"/api/squads/{squad.id}/figures/comparison", headers=coach.headers).json()
    assert box["data"][0]["type"] == "box" and box["data"][0]["x"] == ["Ana <b>"]


def test_report_is_self_contained_html(client, uploaded):
    coach, _, athlete, throws = uploaded
    res = client.get(f"/api/athletes/{athlete.id}/report", headers=coach.headers)
    assert res.status_code == 200 and res.headers["content-type"].startswith("text/html")
    page = res.text
    assert "<h1>Ana &lt;b&gt;</h1>" in page  # names are escaped
    assert "Squad: Throwers · throws: 3" in page
    best = max(throws, key=lambda t: t["peak_speed_mps"])
    # Issue 23: the report keeps the "≈" of a reconstructed best and its range, as the app does.
    mark = "≈" if best["peak_speed_reconstructed"] else ""
    assert f"personal best: {mark}{best['peak_speed_mps']:.2f} m/s" in page
    if best["peak_speed_reconstructed"]:
        assert f"({best['peak_speed_low_mps']:.2f}–{best['peak_speed_high_mps']:.2f})" in page
    assert any(t["peak_speed_reconstructed"] for t in throws), "the fixture has a reconstructed throw"
    assert page.count("≈") >= 1 + sum(bool(t["peak_speed_reconstructed"]) for t in throws)  # recent rows too
    assert "<script src=" not in page  # plotly.js is inlined: opens offline
    assert "Plotly.newPlot" in page and len(page) > 1_000_000


def test_squad_csv_has_every_athletes_throws_with_filters(client, world, uploaded, simulated):
    coach, squad, ana, throws = uploaded
    bo = world.athlete(squad, "Bo")
    bo_throw = client.post("/api/throws", json=upload_body(bo.id, simulated[1], implement_kg=1.0), headers=coach.headers)
    assert bo_throw.status_code == 201, bo_throw.text
    res = client.get(f"/api/squads/{squad.id}/throws.csv", headers=coach.headers)
    assert res.status_code == 200 and res.headers["content-type"].startswith("text/csv")
    assert f'filename="squad-{squad.id}-throws.csv"' in res.headers["content-disposition"]
    header = res.text.split("\n")[0].split(",")
    assert header[:3] == ["athlete_id", "athlete_name", "throw_id"] and "peak_speed_mps" in header
    rows = list(csv.DictReader(io.StringIO(res.text)))
    # "Ana <b>" sorts before "Bo"; each athlete's throws oldest first.
    ana_ids = [t["id"] for t in sorted(throws, key=lambda t: t["captured_at"])]
    assert [r["throw_id"] for r in rows] == [*ana_ids, bo_throw.json()["id"]]
    assert [r["athlete_name"] for r in rows] == ["Ana <b>"] * 3 + ["Bo"]
    # The athlete CSV's columns carry the same values.
    ana_csv = list(csv.DictReader(io.StringIO(client.get(f"/api/athletes/{ana.id}/throws.csv", headers=coach.headers).text)))
    assert [{k: r[k] for k in ana_csv[0]} for r in rows[:3]] == ana_csv
    only_075 = list(csv.DictReader(io.StringIO(
        client.get(f"/api/squads/{squad.id}/throws.csv?implement_kg=0.75", headers=coach.headers).text)))
    assert [r["implement_kg"] for r in only_075] == ["0.75"]
    none = client.get(f"/api/squads/{squad.id}/throws.csv?date_from=2001-01-01&date_to=2001-01-02", headers=coach.headers)
    assert none.text == ",".join(header) + "\n"


def test_squad_csv_is_404_for_another_coach(client, world, uploaded):
    _, squad, _, _ = uploaded
    other = world.user("coach")
    res = client.get(f"/api/squads/{squad.id}/throws.csv", headers=other.headers)
    assert res.status_code == 404 and res.json() == {"detail": "Squad not found"}


def test_figures_follow_the_measured_only_filter(client, uploaded):
    coach, squad, athlete, throws = uploaded
    measured = [t for t in throws if not t["peak_speed_reconstructed"]]
    assert 0 < len(measured) < len(throws)  # the fixture has both kinds, or this proves nothing
    trend = client.get(f"/api/athletes/{athlete.id}/figures/trend?measured_only=true", headers=coach.headers).json()
    traces = {t["name"]: t for t in trend["data"]}
    assert "throw (reconstructed)" not in traces
    assert sorted(traces["throw"]["y"]) == pytest.approx(sorted(t["peak_speed_mps"] for t in measured))
    # The box is drawn from quartiles: with the filter its fences are those of the measured throws.
    box = client.get(f"/api/squads/{squad.id}/figures/comparison?measured_only=true", headers=coach.headers).json()["data"][0]
    assert box["upperfence"] == [pytest.approx(max(t["peak_speed_mps"] for t in measured))]
    assert box["lowerfence"] == [pytest.approx(min(t["peak_speed_mps"] for t in measured))]
    every = client.get(f"/api/squads/{squad.id}/figures/comparison", headers=coach.headers).json()["data"][0]
    assert every["upperfence"] == [pytest.approx(max(t["peak_speed_mps"] for t in throws))]


def test_csv_fit_columns_are_the_speed_distance_fit_per_athlete_and_implement(client, world, simulated):
    """Issue 23: the CSVs carry each athlete's fit of distance on release speed per implement
    (slope, intercept, spread with n - 2) and each throw's residual, checked against numpy."""
    import numpy as np

    coach = world.user("coach")
    squad = world.squad(coach, "Fitters")
    ana = world.athlete(squad, "Ana")
    bo = world.athlete(squad, "Bo")
    distances = {1: 41.5, 2: 47.25, 3: 44.0}
    ids = {}
    for seed, d in distances.items():
        res = client.post("/api/throws", json=upload_body(ana.id, simulated[seed], implement_kg=1.0, measured_distance_m=d),
                          headers=coach.headers)
        assert res.status_code == 201, res.text
        ids[res.json()["id"]] = (res.json()["peak_speed_mps"], d)
    no_distance = client.post("/api/throws", json=upload_body(ana.id, simulated[1], implement_kg=0.75), headers=coach.headers).json()
    bo_throw = client.post("/api/throws", json=upload_body(bo.id, simulated[2], implement_kg=1.0, measured_distance_m=50.0),
                           headers=coach.headers).json()
    x = np.array([v for v, _ in ids.values()])
    y = np.array([d for _, d in ids.values()])
    slope, intercept = np.polyfit(x, y, 1)
    spread = float(np.sqrt(np.sum((y - (intercept + slope * x)) ** 2) / (len(x) - 2)))

    for url in (f"/api/athletes/{ana.id}/throws.csv", f"/api/squads/{squad.id}/throws.csv"):
        rows = {r["throw_id"]: r for r in csv.DictReader(io.StringIO(client.get(url, headers=coach.headers).text))}
        for tid, (v, d) in ids.items():
            r = rows[tid]
            assert int(r["fit_n"]) == 3, url
            assert float(r["fit_slope_m_per_mps"]) == pytest.approx(slope, rel=1e-4), url
            assert float(r["fit_intercept_m"]) == pytest.approx(intercept, rel=1e-4, abs=1e-3), url
            assert float(r["fit_spread_m"]) == pytest.approx(spread, rel=1e-4), url
            assert float(r["fit_residual_m"]) == pytest.approx(d - (intercept + slope * v), abs=1e-3), url
        # 0.75 kg is its own group, with no distance: no line, no residual
        other = rows[no_distance["id"]]
        assert (other["fit_n"], other["fit_slope_m_per_mps"], other["fit_residual_m"]) == ("0", "", ""), url
    squad_rows = {r["throw_id"]: r for r in csv.DictReader(io.StringIO(
        client.get(f"/api/squads/{squad.id}/throws.csv", headers=coach.headers).text))}
    # Bo's one throw is his own fit (one point: no line), not Ana's
    assert (squad_rows[bo_throw["id"]]["fit_n"], squad_rows[bo_throw["id"]]["fit_slope_m_per_mps"]) == ("1", "")


def test_report_and_figures_say_release_speed(client, uploaded):
    """Issue 23: one wording for the headline number, as the app says it ("Release speed"), in the
    athlete report and the server's figures; "peak hand speed" nowhere."""
    coach, squad, athlete, throws = uploaded
    page = client.get(f"/api/athletes/{athlete.id}/report", headers=coach.headers).text
    assert "<th>release speed</th>" in page and "<th>peak speed</th>" not in page
    assert "so the release speed was estimated" in page
    trend = client.get(f"/api/athletes/{athlete.id}/figures/trend", headers=coach.headers).json()
    assert trend["layout"]["title"]["text"] == "Ana <b>: release speed"
    assert trend["layout"]["yaxis"]["title"]["text"] == "release speed (m/s)"
    kg = client.get(f"/api/athletes/{athlete.id}/figures/implements", headers=coach.headers).json()
    assert kg["layout"]["yaxis"]["title"]["text"] == "release speed (m/s)"
    box = client.get(f"/api/squads/{squad.id}/figures/comparison", headers=coach.headers).json()
    assert box["layout"]["title"]["text"] == "Throwers: release speed by athlete" and box["data"][0]["name"] == "release speed"
    speed = client.get(f"/api/throws/{throws[0]['id']}/figures/speed", headers=coach.headers).json()
    assert speed["layout"]["title"]["text"].startswith("Hand speed, release speed ")
    assert [t["name"] for t in speed["data"]][-1] == "release"
    for text in (page, str(trend), str(kg), str(box), str(speed)):
        assert "peak hand speed" not in text.lower()

"""bench_upkeep: both paths of the summaries' upkeep timed, the added one taken, the result a rebuild's."""

from __future__ import annotations

from moladis.app import bench_upkeep


def test_the_upkeep_bench_alternates_the_two_paths_and_checks_a_rebuild(capsys) -> None:
    assert bench_upkeep.main(["--throws-per-athlete", "2", "--throws", "6"]) == 0
    row = capsys.readouterr().out.strip().splitlines()[-1].split(" | ")
    assert row[0] == "| sqlite" and row[1] == "6"
    assert row[5] == "3 of 3" and row[6] == "yes |"
    assert float(row[2]) > 0 and float(row[3]) > 0


def test_the_upkeep_bench_fails_when_the_added_path_is_never_taken(capsys, monkeypatch) -> None:
    from moladis.app.crud import summaries

    monkeypatch.setattr(summaries, "_add_throw", lambda *a: False)
    assert bench_upkeep.main(["--throws-per-athlete", "2", "--throws", "4"]) == 1
    assert capsys.readouterr().out.strip().splitlines()[-1].split(" | ")[5] == "0 of 2"

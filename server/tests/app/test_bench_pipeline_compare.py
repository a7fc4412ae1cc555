"""bench_pipeline_compare: what "equal within rounding, no decision flipped" means (issue 25 round 7)."""

from __future__ import annotations

import numpy as np

from moladis.app.bench_pipeline_compare import differences, plain


def _result(speed: float, flags: list[str], model: str) -> dict:
    return plain({"result": {"peak_speed_mps": speed, "flags": flags, "speed_mps": np.array([1.0, speed])},
                  "fits": [{"stretches": [{"model": model, "alternatives": {"before only": np.ones(2)}}]}]})


def _found(a: dict, b: dict, rtol: float = 1e-9) -> list[str]:
    return differences(a, b, "", rtol, [0.0, "-"])


def test_rounding_passes_and_the_largest_difference_is_reported():
    worst = [0.0, "-"]
    a, b = _result(20.0, ["clipped"], "arm+offset 0.1s constrained"), _result(20.0 * (1 + 1e-12), ["clipped"],
                                                                            "arm+offset 0.1s constrained")
    assert differences(a, b, "", 1e-9, worst) == []
    assert 5e-13 < worst[0] < 2e-12 and worst[1] in (".result.peak_speed_mps", ".result.speed_mps")


def test_a_number_beyond_the_tolerance_a_flag_and_a_chosen_candidate_are_each_differences():
    base = _result(20.0, ["clipped"], "arm+offset 0.1s constrained")
    assert _found(base, _result(20.0 * (1 + 1e-8), ["clipped"], "arm+offset 0.1s constrained")) == [
        ".result.peak_speed_mps: 20.0 vs 20.0000002 (relative 1e-08)",
        ".result.speed_mps: relative difference 1e-08 > 1e-09"]
    assert _found(base, _result(20.0, ["clipped", "open_interval"], "arm+offset 0.1s constrained")) == [
        ".result.flags: 1 vs 2 items"]
    assert _found(base, _result(20.0, ["clipped"], "arm+pivot 0.1s constrained")) == [
        ".fits[0].stretches[0].model: 'arm+offset 0.1s constrained' vs 'arm+pivot 0.1s constrained'"]
    other = _result(20.0, ["clipped"], "arm+offset 0.1s constrained")
    other["fits"][0]["stretches"][0]["alternatives"] = {"after only": np.ones(2)}
    assert _found(base, other) == [".fits[0].stretches[0].alternatives: keys ['after only', 'before only'] in one "
                                   "only (or reordered)"]

"""The ablation bench's variants take out exactly the strategy they name (bench_ablation.py)."""

from __future__ import annotations

import pytest

from moladis.kinematics import SENSOR_MODELS, simulate_throw
from moladis.kinematics.pipeline import process_moladis
from moladis.kinematics.policy import ReconstructionPolicy
from moladis_bench.bench_ablation import VARIANTS, WithoutConstrained, WithoutLeverArm, WithoutSmooth, render, run


@pytest.fixture(scope="module")
def clipped_throw():
    samples, truth = simulate_throw(3, "lsm9ds1_16g", 22.0)  # the speed bench's capture: ~200 ms clipped
    assert truth.clipped_ms > 50
    return samples


def _number_from(samples, **kwargs) -> str:
    return process_moladis(samples, accel_range_g=SENSOR_MODELS["lsm9ds1_16g"].accel_range_g, **kwargs).number_from


def test_each_variant_falls_through_to_the_next_rule(clipped_throw):
    assert _number_from(clipped_throw) == "smooth_refit"
    assert _number_from(clipped_throw, policy=ReconstructionPolicy(smooth=WithoutSmooth())) == "constrained_fit"
    both = ReconstructionPolicy(smooth=WithoutSmooth(), constrained=WithoutConstrained())
    assert _number_from(clipped_throw, policy=both) == "lever_arm_fit"
    none = ReconstructionPolicy(smooth=WithoutSmooth(), constrained=WithoutConstrained(),
                                unconstrained=WithoutLeverArm())
    result = process_moladis(clipped_throw, policy=none)
    assert result.number_from == "none" and not result.peak_speed_reconstructed
    assert "clip_fit_poor" in result.flags  # every stretch fell back


def test_table_has_a_row_per_variant_and_class():
    rows = run({"simulator": None}, 1)
    assert {r.variant for r in rows} == set(VARIANTS)
    text = render(rows, 1, 1.0)
    for variant in VARIANTS:
        assert f"| {variant} |" in text


def test_a_capture_cut_after_release_is_where_the_lever_arm_fit_gives_the_number(clipped_throw):
    from moladis_bench.bench_ablation import CUT_AFTER_RELEASE_S, cut_after

    _, truth = simulate_throw(3, "lsm9ds1_16g", 22.0)
    cut = cut_after(clipped_throw, truth.peak_time_s + CUT_AFTER_RELEASE_S)
    assert len(cut.time_s) < len(clipped_throw.time_s)
    full = process_moladis(cut)
    assert "no_still_end" in full.flags
    assert full.number_from == "lever_arm_fit"
    assert process_moladis(cut, policy=ReconstructionPolicy(unconstrained=WithoutLeverArm())).number_from == "none"

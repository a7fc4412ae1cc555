"""Issue 22 step 1: restructuring the reconstruction leaves every output as it was.

The goldens were recorded from main 7abe0e4, before the restructuring (golden_cases.py says how);
every case is processed again here and compared field by field: the peak, both intervals (the
pipeline's own and the calibrated one), the flags, the strategy that gave the number, the release
metrics and a sample of the trajectory. Within 1e-6 relative or 1e-5 absolute (RELATIVE, ABSOLUTE:
summation order, the restructuring's and the CPU's), nothing more.
"""

from __future__ import annotations

import json
import math

import pytest

from golden_cases import GOLDEN, captures, outputs, variants_for

# Not bit for bit: another CPU takes other SIMD paths in numpy's and numba's reductions (the
# goldens' machine and an AMD EPYC without AVX-512 differ by up to 7.3e-6 absolute, 2.7e-5 relative
# on a 0.035 m position, 6e-8 relative on a peak), which the iterative fits carry on. A
# restructuring mistake moves outputs by orders of magnitude more; a peak 1e-5 off still fails.
RELATIVE = 1e-6
ABSOLUTE = 1e-5  # m/s, m, degrees: for values that are ~0


@pytest.fixture(scope="module")
def recorded():
    return json.loads(GOLDEN.read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def fresh():
    out = {}
    for name, (samples, rng) in captures().items():
        for variant in variants_for(name):
            out[name + variant] = outputs(samples, rng, variant)
    return out


def _differences(path: str, want, got) -> list[str]:
    if isinstance(want, dict):
        if set(want) != set(got):
            return [f"{path}: keys {sorted(want)} expected, got {sorted(got)}"]
        return [d for k in want for d in _differences(f"{path}.{k}", want[k], got[k])]
    if isinstance(want, list):
        if len(want) != len(got):
            return [f"{path}: {len(want)} items expected, got {len(got)}"]
        return [d for i, (w, g) in enumerate(zip(want, got)) for d in _differences(f"{path}[{i}]", w, g)]
    if isinstance(want, float) and not isinstance(got, bool) and isinstance(got, (int, float)):
        if math.isclose(want, got, rel_tol=RELATIVE, abs_tol=ABSOLUTE):
            return []
        return [f"{path}: {want!r} expected, got {got!r}"]
    return [] if want == got else [f"{path}: {want!r} expected, got {got!r}"]


def test_the_cases_are_the_recorded_ones(recorded, fresh):
    assert sorted(fresh) == sorted(recorded)
    # The set reaches every class the interval is calibrated on and every path of the policy.
    classes = {(o["exact"]["clipped_axes"], o["exact"]["highg_fused"]) for o in recorded.values()}
    assert {(0, False), (1, False), (2, False), (3, False), (0, True), (1, True), (2, True)} <= classes
    flags = {f for o in recorded.values() for f in o["summary"]["flags"]}
    assert {"accel_clipped", "clip_fit_poor", "no_still_end", "highg_misaligned"} <= flags


def test_every_output_is_unchanged(recorded, fresh):
    diffs = [d for name in sorted(recorded) for d in _differences(name, recorded[name], fresh[name])]
    assert not diffs, f"{len(diffs)} outputs moved, first ones:\n" + "\n".join(diffs[:25])


def test_the_comparison_sees_a_change(recorded):
    """The comparison itself can fail: a peak 1e-5 off is reported."""
    name = sorted(recorded)[0]
    moved = json.loads(json.dumps(recorded[name]))
    moved["exact"]["peak_speed_mps"] *= 1.0 + 1e-5
    moved["summary"]["flags"] = moved["summary"]["flags"] + ["clip_fit_poor"]
    diffs = _differences(name, recorded[name], moved)
    assert len(diffs) == 2 and "peak_speed_mps" in diffs[0]

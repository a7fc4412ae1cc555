"""The constrained fit's compiled kernels (fit_kernels) against its numpy reference (issue 25 round 8).

Equal within rounding (the sums run in another order than BLAS's) and no decision flipped:
every chosen candidate, alternative set, flag and string the same. The fallback to the numpy
reference where a system is singular, and the warm-up covering the types a real fit passes
(so no compilation lands in a request), are checked too."""

from __future__ import annotations

import numpy as np
import pytest

from moladis.app.bench_pipeline_compare import differences, plain, simulate_sensor_range
from moladis.kinematics import clip_constrained, fit_kernels, process_imu, simulate_throw

SEEDS = range(6)
SENSOR = "lsm9ds1_8g"  # every simulated throw clips at 8 g, so each runs the constrained fit


def _run(compiled: bool, monkeypatch) -> dict:
    monkeypatch.setattr(clip_constrained, "COMPILED", compiled)
    fits: list = []
    original = clip_constrained.ConstrainedFit.reconstruct

    def recording(self, capture, clip, base=None):  # noqa: ANN001, ANN202
        out = original(self, capture, clip, base)
        fits.append(plain({"accel_g": out.accel_g, "stretches": [
            {"model": f.model, "scores": getattr(f, "scores", None), "alternatives": getattr(f, "alternatives", None),
             "unexplained_mps": getattr(f, "unexplained_mps", None)} for f in out.stretches]}))
        return out

    monkeypatch.setattr(clip_constrained.ConstrainedFit, "reconstruct", recording)
    results = {}
    for seed in SEEDS:
        fits.clear()
        samples, _ = simulate_throw(seed, SENSOR)
        with np.errstate(all="ignore"):
            result = process_imu(samples, accel_range_g=simulate_sensor_range(SENSOR))
        results[seed] = {"result": plain(result), "fits": list(fits)}
    monkeypatch.setattr(clip_constrained.ConstrainedFit, "reconstruct", original)
    return results


_REFERENCE: dict = {}


def _reference(monkeypatch) -> dict:
    """The numpy reference's results, computed once for the tests that compare with them."""
    if not _REFERENCE:
        _REFERENCE.update(_run(False, monkeypatch))
    return _REFERENCE


def _count_calls(monkeypatch, name: str) -> list:
    calls = []
    kernel = getattr(fit_kernels, name)

    def counted(*a):  # noqa: ANN002, ANN202
        out = kernel(*a)
        calls.append(out)
        return out

    monkeypatch.setattr(fit_kernels, name, counted)
    return calls


def test_the_compiled_fit_equals_the_numpy_reference_within_rounding_and_no_decision_flips(monkeypatch):
    reference = _reference(monkeypatch)
    calls = _count_calls(monkeypatch, "active_set_fits")
    compiled = _run(True, monkeypatch)
    stretches = [s for r in reference.values() for fit in r["fits"] for s in fit["stretches"]]
    fitted = sum(1 for s in stretches if s["model"] != "none")
    assert fitted >= 4, f"expected at least 4 fitted stretches to compare, got {fitted}"
    # Each fitted stretch: one batch of every candidate, one of the chosen one's shifted fits.
    assert len(calls) >= 2 * fitted, f"expected the kernel in every fit ({2 * fitted} calls), got {len(calls)}"
    assert not any(singular for *_, singular in calls)
    worst = [0.0, "-"]
    assert differences(reference, compiled, "", 1e-9, worst) == []
    assert worst[0] < 1e-9


def test_a_singular_system_in_a_kernel_hands_the_batch_to_the_numpy_reference(monkeypatch):
    """Both kernels report a zero pivot in every batch: the results are then the reference's,
    bit for bit (the garbage they return alongside is never used)."""
    reference = _reference(monkeypatch)
    fits, normals = fit_kernels.active_set_fits, fit_kernels.normal_equations
    seen = []

    def singular_fit(*a):  # noqa: ANN002, ANN202
        x, rows, solved, _ = fits(*a)
        seen.append("fit")
        return x * np.nan, rows * np.nan, solved, True

    def singular_plain(*a):  # noqa: ANN002, ANN202
        normal, rhs, status = normals(*a)
        seen.append("normal")
        status[-1] = -1
        return normal * np.nan, rhs * np.nan, status

    monkeypatch.setattr(fit_kernels, "active_set_fits", singular_fit)
    monkeypatch.setattr(fit_kernels, "normal_equations", singular_plain)
    # The held-out score is not a solve: here it is the reference's arithmetic, so all is bitwise.
    monkeypatch.setattr(fit_kernels, "rms_residual", lambda a, y, x: float(np.sqrt(np.mean((a @ x - y) ** 2))))
    handed = _run(True, monkeypatch)
    assert {"fit", "normal"} <= set(seen)
    assert differences(reference, handed, "", 0.0, [0.0, "-"]) == []


def test_the_solver_kernel_matches_lapack_and_reports_a_zero_pivot():
    rng = np.random.default_rng(3)
    for p in (3, 6, 15):
        a = rng.normal(size=(2 * p, p))
        normal = a.T @ a
        r = rng.normal(size=p)
        x = np.empty(p)
        assert fit_kernels._solve_scaled(normal, r, p, 1e-9, x)
        s = 1.0 / np.sqrt(normal.diagonal())
        expected = np.linalg.solve(normal * s[:, None] * s[None, :] + 1e-9 * np.eye(p), r * s) * s
        np.testing.assert_allclose(x, expected, rtol=1e-10)
    ones = np.ones((2, 2))
    with pytest.raises(np.linalg.LinAlgError):
        np.linalg.solve(ones, np.ones(2))
    assert not fit_kernels._solve_scaled(ones, np.ones(2), 2, 0.0, np.empty(2))


def test_warm_up_compiles_the_types_a_real_fit_passes():
    fit_kernels.warm_up()
    kernels = ("normal_equations", "active_set_fits", "rms_residual", "prefix_product", "quat_multiply",
               "quat_to_matrix", "rotate_rows", "zupt_velocity", "integrate_position",
               "rotate_rows_many", "weighted_impulse")
    before = {k: len(getattr(fit_kernels, k).signatures) for k in kernels}
    assert before == {k: 1 for k in kernels}
    samples, _ = simulate_throw(0, SENSOR)
    with np.errstate(all="ignore"):
        process_imu(samples, accel_range_g=simulate_sensor_range(SENSOR))
    after = {k: len(getattr(fit_kernels, k).signatures) for k in before}
    assert after == before, f"a real fit compiled new signatures: {before} -> {after}"


def test_the_compiled_gyro_prefix_product_is_bit_for_bit_the_numpy_passes(monkeypatch):
    from moladis.kinematics import quaternion as quat

    rng = np.random.default_rng(11)
    gyro = rng.normal(scale=8.0, size=(2856, 3))
    dt = np.full(2856, 1 / 476)
    q0 = np.array([0.9, 0.1, -0.3, 0.2]) / np.linalg.norm([0.9, 0.1, -0.3, 0.2])
    monkeypatch.setattr(quat, "COMPILED", False)
    reference = quat.integrate_gyro(q0, gyro, dt)
    monkeypatch.setattr(quat, "COMPILED", True)
    compiled = quat.integrate_gyro(q0, gyro, dt)
    assert np.array_equal(compiled, reference)
    assert not np.array_equal(compiled[1:], np.broadcast_to(q0, (2855, 4)))  # it did turn


def test_the_compiled_rotations_are_bit_for_bit_numpy(monkeypatch):
    """quat_multiply (one row by many, many by one, many by many), quat_to_matrix and
    rotate_rows against the numpy they replace, exactly; shapes the kernels do not take
    (single quaternions, (k, n, 4) stacks, mismatched lengths) still go to numpy."""
    from moladis.kinematics import quaternion as quat

    rng = np.random.default_rng(12)
    many = rng.normal(size=(2856, 4))
    other = rng.normal(size=(2856, 4))
    one = rng.normal(size=4)
    v = rng.normal(size=(2856, 3))
    rot = quat.to_matrix_reference(many)
    for p, q in ((one, many), (many, one), (many, other), (one[None], other), (one, one)):
        compiled = quat.multiply(p, q)
        assert np.array_equal(compiled, quat.multiply_reference(p, q)) and compiled.shape == np.broadcast_shapes(
            np.shape(p), np.shape(q))
    assert np.array_equal(quat.to_matrix(many), rot)
    assert np.array_equal(quat.to_matrix(many[5]), quat.to_matrix_reference(many[5]))  # one: numpy
    assert np.array_equal(quat.to_matrix(many.reshape(2, 1428, 4)), rot.reshape(2, 1428, 3, 3))
    assert np.array_equal(quat.rotate_rows(rot, v), np.einsum("nij,nj->ni", rot, v))
    assert np.array_equal(quat.rotate_rows(rot[100:400], v[100:400] - v[99:399]),
                          np.einsum("nij,nj->ni", rot[100:400], v[100:400] - v[99:399]))
    # Another layout: numpy's einsum adds the terms in another order there; within rounding.
    transposed = np.transpose(rot, (0, 2, 1))
    assert np.allclose(quat.rotate_rows(transposed, v), np.einsum("nij,nj->ni", transposed, v), rtol=1e-15, atol=1e-15)
    deltas = rng.normal(size=(7, 300, 3))
    assert np.array_equal(quat.rotate_rows_many(rot[100:400], deltas), np.einsum("nij,knj->kni", rot[100:400], deltas))
    assert np.array_equal(quat.rotate(many[:900], v[:900]), np.einsum("...ij,...j->...i", rot[:900], v[:900]))
    # clip_smooth.axis_fit's impulse, with its strided slice of the rotations as einsum gets it.
    rows = np.flatnonzero(rng.random(2856) < 0.05)
    w, sign, basis = rng.random(2856)[rows], np.sign(rng.normal(size=len(rows))), rng.normal(size=(len(rows), 17))
    for axis in range(3):
        assert np.array_equal(fit_kernels.weighted_impulse(w, np.ascontiguousarray(rot[rows][:, :, axis]), sign, basis),
                              np.einsum("k,ki,k,km->im", w, rot[rows][:, :, axis], sign, basis))
    with pytest.raises(ValueError):
        quat.multiply(many, other[:7])  # numpy's broadcast error, not a kernel reading past the end
    assert quat.multiply(many[:0], one).shape == (0, 4)
    monkeypatch.setattr(fit_kernels, "quat_multiply", None)  # the switch: numpy, no kernel called
    monkeypatch.setattr(quat, "COMPILED_ROTATIONS", False)
    assert np.array_equal(quat.multiply(one, many), quat.multiply_reference(one, many))


@pytest.mark.parametrize("still_at", ["both ends", "none", "start only", "end only", "every other"])
def test_the_compiled_zupt_velocity_and_position_are_bit_for_bit_numpy(monkeypatch, still_at):
    """Motion runs that close still (drift ramp), that run to the end (kept), that start at
    sample 0, and one-sample runs: the compiled sums equal the numpy references exactly."""
    from moladis.kinematics import integration

    rng = np.random.default_rng(13)
    n = 2856
    time_s = np.cumsum(rng.uniform(0.0019, 0.0023, n))
    accel = rng.normal(scale=30.0, size=(n, 3))
    still = np.zeros(n, bool)
    if still_at in ("both ends", "start only"):
        still[:300] = True
    if still_at in ("both ends", "end only"):
        still[-200:] = True
    if still_at == "both ends":
        still[1200:1260] = still[1500] = True
    if still_at == "every other":
        still[::2] = True
    velocity = integration.zupt_velocity(accel, time_s, still)
    assert np.array_equal(velocity, integration.zupt_velocity_reference(accel, time_s, still))
    assert np.array_equal(integration.integrate_position(velocity, time_s),
                          integration.integrate_position_reference(velocity, time_s))
    assert np.abs(velocity[~still]).max() > 0.01 and not velocity[still].any()  # it integrated
    monkeypatch.setattr(fit_kernels, "zupt_velocity", None)  # the switch: numpy, no kernel called
    monkeypatch.setattr(integration, "COMPILED", False)
    assert np.array_equal(integration.zupt_velocity(accel, time_s, still), velocity)

"""The true signals obey the physics they claim to, checked from the pose alone.

Every test here takes the body's closed-form pose (position and orientation) and derives what it
needs on its own grid, so a wrong sign of gravity, a transposed rotation, a gyroscope in the
wrong frame or an aliasing term in the generator fails."""

from __future__ import annotations

import numpy as np
from scipy.integrate import cumulative_simpson
from scipy.spatial.transform import Rotation

from moladis_bench.sessions.blind.body import GRAVITY_MPS2, true_signals

FINE_HZ = 476.0 * 8


def _velocity_from_positions(body, t: np.ndarray) -> np.ndarray:
    """Central differences of the pose on the test's own step (not the generator's)."""
    h = 5e-5
    p_plus, _ = body.pose(t + h)
    p_minus, _ = body.pose(t - h)
    return (p_plus - p_minus) / (2 * h)


def test_specific_force_integrates_back_to_the_velocity(physics_session):
    """v(t) = v(t0) + integral of (R f g0 + g) dt reproduces the pose's velocity through
    every throw, from the still before the wind-up to the rest after it."""
    body = physics_session.body
    for tr in physics_session.truth.throws:
        t = np.arange(tr["windup_start_s"] - 0.5, tr["rest_start_s"] + 0.5, 1 / FINE_HZ)
        sig = true_signals(body, t)
        accel_earth = np.einsum("nij,nj->ni", sig.rotation, sig.specific_force_g) * GRAVITY_MPS2
        accel_earth[:, 2] -= GRAVITY_MPS2
        v_true = _velocity_from_positions(body, t)
        v_int = v_true[0] + cumulative_simpson(accel_earth, x=t, axis=0, initial=0.0)
        err = np.abs(v_int - v_true).max()
        assert err < 0.02, f"throw at {tr['release_s']} s: velocity from the specific force " \
                           f"drifts {err:.4f} m/s from the pose's (expected < 0.02)"


def test_gyro_integrates_back_to_the_orientation(physics_session):
    """Each fine step's rotation R_k^T R_k+1 is exp(mean rate * dt) of the gyro; the sum of the
    step errors bounds how far the integrated gyro can drift from the pose over a throw."""
    body = physics_session.body
    for tr in physics_session.truth.throws:
        t = np.arange(tr["windup_start_s"] - 0.5, tr["rest_start_s"] + 0.5, 1 / FINE_HZ)
        sig = true_signals(body, t)
        rot = Rotation.from_matrix(sig.rotation)
        step = (rot[:-1].inv() * rot[1:]).as_rotvec()
        w = np.radians(sig.gyro_dps)
        predicted = 0.5 * (w[:-1] + w[1:]) * np.diff(t)[:, None]
        drift_deg = np.degrees(np.linalg.norm(step - predicted, axis=1).sum())
        turned_deg = np.degrees(np.linalg.norm(step, axis=1).sum())
        assert turned_deg > 300, f"the throw at {tr['release_s']} s turns only {turned_deg:.0f} deg"
        assert drift_deg < 0.5, f"throw at {tr['release_s']} s: integrated gyro drifts up to " \
                                f"{drift_deg:.3f} deg from the pose (expected < 0.5)"


def test_peak_speed_is_the_requested_speed(physics_session):
    for tr in physics_session.truth.throws:
        t = np.arange(tr["release_s"] - 0.4, tr["release_s"] + 0.4, 1e-4)
        speed = np.linalg.norm(_velocity_from_positions(physics_session.body, t), axis=1)
        peak = speed.max()
        assert abs(peak / tr["requested_speed_mps"] - 1) < 0.01, \
            f"peak {peak:.3f} m/s, requested {tr['requested_speed_mps']} m/s"
        assert abs(t[np.argmax(speed)] - tr["release_s"]) < 1e-3, \
            f"speed peaks at {t[np.argmax(speed)]:.4f} s, truth says release at {tr['release_s']}"
        assert abs(peak - tr["peak_speed_mps"]) < 0.01


def test_release_is_at_shoulder_height_at_the_launch_angle(physics_session):
    a = physics_session.body.athlete
    for tr in physics_session.truth.throws:
        t = np.array([tr["release_s"]])
        pos, _ = physics_session.body.pose(t)
        v = _velocity_from_positions(physics_session.body, t)[0]
        launch = np.degrees(np.arctan2(v[2], np.hypot(v[0], v[1])))
        assert 29.5 < launch < 40.5, f"launch angle {launch:.1f} deg"
        shoulder = a.hip_height_m + a.trunk_len_m
        assert abs(pos[0, 2] - shoulder) < 0.35, \
            f"release at {pos[0, 2]:.2f} m, shoulder at {shoulder:.2f} m"


def test_throws_rotate_the_way_the_throwing_hand_turns(physics_session):
    """Right-handers turn anticlockwise seen from above, left-handers clockwise: the earth-frame
    vertical rate at release has the sign of the hand, and the hand moves towards +x."""
    for tr in physics_session.truth.throws:
        t = np.array([tr["release_s"]])
        sig = true_signals(physics_session.body, t)
        w_earth = sig.rotation[0] @ sig.gyro_dps[0]
        sign = 1 if tr["hand"] == "right" else -1
        assert sign * w_earth[2] > 300, f"{tr['hand']}-handed: vertical rate {w_earth[2]:.0f} dps"
        assert sig.velocity_mps[0, 0] > 0.5 * sig.speed_mps[0], "release not towards +x"


def test_no_energy_above_nyquist_in_the_true_signals(physics_session):
    """The true signals are band-limited: sampling them at 476 Hz does not alias."""
    s = physics_session
    segments = [(tr["windup_start_s"] - 1, tr["rest_start_s"] + 1) for tr in s.truth.throws]
    segments += [(a["start_s"], a["end_s"]) for a in s.truth.activities
                 if a["kind"] in ("walk_out", "walk_back", "shake_out", "talk", "walk")]
    assert len(segments) >= 3
    for lo, hi in segments:
        t = np.arange(lo, hi, 1 / FINE_HZ)
        sig = true_signals(s.body, t)
        freq = np.fft.rfftfreq(len(t), 1 / FINE_HZ)
        for name, x in (("specific force", sig.specific_force_g), ("gyro", sig.gyro_dps)):
            x = (x - x.mean(axis=0)) * np.hanning(len(t))[:, None]
            energy = (np.abs(np.fft.rfft(x, axis=0)) ** 2).sum(axis=1)
            frac = energy[freq > 238.0].sum() / energy.sum()
            assert frac < 1e-10, f"{name} {lo:.1f}-{hi:.1f} s: {frac:.2e} of the energy above 238 Hz"


def test_still_periods_are_still(physics_session):
    stills = physics_session.truth.stills
    assert len(stills) >= 3
    for st in stills:
        t = np.arange(st["start_s"], st["end_s"], 1 / 476.0)
        sig = true_signals(physics_session.body, t)
        rate = np.linalg.norm(sig.gyro_dps, axis=1).max()
        load = np.abs(np.linalg.norm(sig.specific_force_g, axis=1) - 1).max()
        assert rate < 1.0, f"still {st} turns at {rate:.2f} dps"
        assert load < 0.005, f"still {st}: |f| departs {load:.4f} g from 1 g"
        assert sig.speed_mps.max() < 0.02

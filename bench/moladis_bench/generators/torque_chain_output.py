"""torque_chain: from the integrated joint angles to the sensor's world track.

The RK4 nodes (every 12 fine samples) carry q, dq/dt and d2q/dt2 (from the equations of motion),
so a quintic Hermite per interval joins them C2: the caller's second differences see no kinks.
"""

from __future__ import annotations

import numpy as np

from .base import knot_profile, rot_z


def quintic_resample(states: np.ndarray, accels: np.ndarray, step_s: float, stride: int):
    """q on the fine grid from node states (q, qd) and accelerations: C2 quintic Hermite."""
    p0, p1 = states[:-1, :4], states[1:, :4]
    v0, v1 = states[:-1, 4:] * step_s, states[1:, 4:] * step_s
    a0, a1 = accels[:-1] * step_s ** 2, accels[1:] * step_s ** 2
    s = (np.arange(stride) / stride)[None, :, None]
    s2, s3, s4, s5 = s * s, s ** 3, s ** 4, s ** 5
    h0 = 1 - 10 * s3 + 15 * s4 - 6 * s5
    h1 = s - 6 * s3 + 8 * s4 - 3 * s5
    h2 = 0.5 * (s2 - 3 * s3 + 3 * s4 - s5)
    h3 = 0.5 * (s3 - 2 * s4 + s5)
    h4 = -4 * s3 + 7 * s4 - 3 * s5
    h5 = 10 * s3 - 15 * s4 + 6 * s5
    q = (h0 * p0[:, None] + h1 * v0[:, None] + h2 * a0[:, None] + h3 * a1[:, None]
         + h4 * v1[:, None] + h5 * p1[:, None])
    q = np.concatenate([q.reshape(-1, 4), states[-1:, :4]])
    return q


def forearm_roll_rad(sim) -> np.ndarray:
    """Pronation / supination at its own pace: knots every ~0.45 s from the first movement."""
    if getattr(sim, "roll_fine", None) is None:
        d, tl, t = sim.d, sim.d["timeline"], sim.t
        knots_t = np.linspace(tl.move_s, tl.rest_s, len(d["roll_deg"]) + 2)
        knots_v = [0.0, *d["roll_deg"], 0.0]
        sim.roll_fine = np.radians(knot_profile(t, knots_t, knots_v))
    return sim.roll_fine


def sensor_track(sim, q: np.ndarray, sl: slice, axis_frame: bool = False):
    """World position and sensor-to-world rotation for joint angles q on fine samples sl (or,
    with axis_frame, relative to the travelling, tilting spin axis: the chain's own frame)."""
    b, d = sim.body, sim.d
    phi, t1, t2, t3 = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    psi = phi - 0.5 * np.pi + t1
    cp, sp, c2, s2, c3, s3 = np.cos(psi), np.sin(psi), np.cos(t2), np.sin(t2), np.cos(t3), np.sin(t3)
    zero = np.zeros_like(cp)
    u = np.stack([c2 * cp, c2 * sp, s2], -1)
    h = np.stack([-sp, cp, zero], -1)
    w = np.stack([-s2 * cp, -s2 * sp, c2], -1)
    f = c3[:, None] * u + s3[:, None] * h
    g = -s3[:, None] * u + c3[:, None] * h
    roll = forearm_roll_rad(sim)[sl]
    cr, sr = np.cos(roll)[:, None], np.sin(roll)[:, None]
    g_r = cr * g + sr * w
    back = -sr * g + cr * w  # the back of the forearm, rolled
    shoulder = b.shoulder_radius_m * np.stack([np.sin(phi), -np.cos(phi), zero], -1)
    along = b.forearm_m - d["sensor_proximal_m"]
    p_a = shoulder + b.upper_arm_m * u + along * f + d["sensor_height_m"] * back
    forearm = np.stack([f, g_r, back], -1)  # columns: x along the forearm (elbow -> wrist)
    if axis_frame:
        return p_a, forearm @ d["mount"]
    # the chain's own frame turned by the heading that sends the release along +x, then tilted
    heading = rot_z(np.array(-sim.align_rad))
    frame = sim.frame_fine[sl] @ heading
    position = sim.origin_fine[sl] + np.einsum("nij,nj->ni", frame, p_a) + d["sway_m"] * d["sway"][sl]
    rotation = frame @ forearm @ d["mount"]
    return position, rotation

"""torque_chain: a discus throw that comes out of integrating the equations of motion.

A torque-driven chain (trunk turning about the spin axis; shoulder horizontal angle and
elevation; elbow flexion; the discus at the hand) is integrated with fixed-step RK4
(torque_chain_dynamics). Nothing about the arm's angles is prescribed in the turn or the
delivery: the joint torques are smooth bumps timed to the phases of the throw plus weak muscle
stiffness round a loose plan, gravity is held by the muscles, and passive joint limits are
smooth stiff springs. The whip is the chain's own: the trunk is driven in the entry and the
second single support, braked in the delivery (the blocking left side) while the shoulder
adducts, and the arm overtakes it. The swings before the turn and the recovery after it follow
their plan more closely (stiffer muscles); the forearm's roll is kinematic.

The chain's base (the spin axis) travels across the circle and tilts backwards (the shoulder
plane: lean plus shoulder-axis tilt) kinematically: that motion is not fed back into the
chain's equations, so the dynamics do not depend on the heading, and the heading and the
tilt at release are fitted afterwards without re-integrating (release along +x, the drawn
release angle). Calibrated by re-integration: the delivery torques' scale (peak sensor speed
within 0.3 % of the target) and the entry drive's (the mid-turn speed).
"""

from __future__ import annotations

import math

import numpy as np

from .base import (
    GRAVITY_MPS2,
    Motion,
    band_limited_noise,
    check_grid,
    draw_timeline,
    gaussian_blur,
    knot_profile,
    mounting_rotation,
    progress_profile,
    rot_x,
    rot_y,
    smooth_window,
)
from .torque_chain_dynamics import Body, Chain, integrate
from .torque_chain_output import quintic_resample, sensor_track

NODE_STRIDE = 16  # fine-grid samples per RK4 step (4.2 ms on the 3808 Hz grid)
SPEED_TOLERANCE = 0.003
RELEASE_RAMP_S = 0.12  # the discus' mass fades from the hand over 120 ms (C-infinity; see README)
ANGLE_BLUR_S = 0.008  # Gaussian blur of the resampled joint angles
SENSOR_PROXIMAL_M = (0.02, 0.04)  # sensor centre proximal to the wrist
LIMITS_DEG = {"shoulder_horizontal": (-75.0, 140.0), "shoulder_elevation": (-84.0, 60.0),
              "elbow_flexion": (-2.0, 140.0)}  # passive ranges; the springs stiffen past them
# over which a limit spring reaches its full stiffness: wide at the shoulder, where the arm
# arrives fast after release (with a 10 deg onset, seed 8 at 25 m/s had 4e-6..6e-6 of the
# energy above 50 Hz)
LIMIT_HZ = {"shoulder_horizontal": 6.0, "shoulder_elevation": 12.0, "elbow_flexion": 12.0}  # stiffness
LIMIT_WIDTH_DEG = {"shoulder_horizontal": 25.0, "shoulder_elevation": 10.0, "elbow_flexion": 10.0}
BUMP_AREA = 1.2069  # integral of exp(1 - 1/(1 - x^2)) over [-1, 1]
MAX_CALIBRATION_RUNS = 10


# de Leva (1996), Table 4 (as recalled, not re-checked): mass % of body mass, COM % of the
# segment from its proximal end, radii of gyration % (sagittal, transverse, longitudinal)
DE_LEVA = {
    "male": {"upper": (2.71, 57.72, 28.5, 26.9, 15.8), "fore": (1.62, 45.74, 27.6, 26.5, 12.1),
             "hand": (0.61, 79.00, 62.8, 51.3, 40.1)},
    "female": {"upper": (2.55, 57.54, 27.8, 26.0, 14.8), "fore": (1.38, 45.59, 26.1, 25.7, 9.4),
               "hand": (0.56, 74.74, 53.1, 45.4, 33.5)},
}


def motion(rng: np.random.Generator, time_s: np.ndarray, release_speed_mps: float) -> Motion:
    check_grid(time_s)
    if not 5.0 <= release_speed_mps <= 30.0:
        raise ValueError(f"release speed must be 5-30 m/s, got {release_speed_mps}")
    d = _draw(rng, time_s, release_speed_mps)
    sim = _Simulation(d, time_s)
    sim.calibrate(release_speed_mps)
    position, rotation, release_s = sim.finish()
    return Motion(time_s, position, rotation, release_s, sim.params(position, release_s))


# --- drawing the thrower and the plan ----------------------------------------------------------


def _draw(rng: np.random.Generator, time_s: np.ndarray, release_speed_mps: float) -> dict:
    tl = draw_timeline(rng, float(time_s[-1]))
    d: dict = {"timeline": tl, **tl.as_params()}
    female = rng.uniform() < 0.3
    d["female"] = float(female)
    d["body_height_m"] = rng.uniform(1.75, 1.90) if female else rng.uniform(1.80, 2.05)
    d["body_mass_kg"] = rng.uniform(80.0, 100.0) if female else rng.uniform(90.0, 120.0)
    d["disc_mass_kg"] = 1.0 if female else 2.0
    d["shoulder_radius_m"] = rng.uniform(0.42, 0.56)  # right shoulder from the left-side axis
    d["sensor_proximal_m"] = rng.uniform(*SENSOR_PROXIMAL_M)
    d["sensor_height_m"] = rng.uniform(0.015, 0.025)  # on the back of the forearm
    d["trunk_inertia_coeff"] = rng.uniform(0.008, 0.012)  # I = c m H^2 about the spin axis
    d["release_angle_target_deg"] = rng.uniform(31.0, 41.0)
    d["tilt_turn_frac"] = rng.uniform(0.3, 0.5)  # of the release tilt, through the turn
    d["tilt_sideways_deg"] = rng.uniform(-4.0, 4.0, 3)
    # the turn's drive: mid-turn hand speed, as a share of the release speed
    share = 0.5 - 0.03 * max(0.0, 14.0 - release_speed_mps)  # slow throws: a weaker entry still
    d["mid_speed_mps"] = float(min(rng.uniform(8.5, 11.5), share * release_speed_mps))
    d["second_single_drive"] = rng.uniform(0.25, 0.5)  # of the entry drive
    d["delivery_drive_share"] = rng.uniform(0.5, 0.8)  # trunk drive / shoulder adduction
    d["brake_share"] = rng.uniform(1.2, 1.7)  # trunk brake / trunk drive
    d["windup_deg"] = rng.uniform(80.0, 130.0)
    d["swing_front_deg"] = rng.uniform(20.0, 45.0)
    # the arm's loose plan (deg): horizontal angle (+ ahead), elevation, elbow
    d["arm_rest"] = [rng.uniform(-10.0, 5.0), rng.uniform(-72.0, -62.0), rng.uniform(10.0, 25.0)]
    d["arm_swing_front"] = [rng.uniform(15.0, 35.0), rng.uniform(-30.0, -15.0), rng.uniform(10.0, 25.0)]
    d["arm_swing_back"] = [rng.uniform(-50.0, -35.0), rng.uniform(-10.0, 0.0), rng.uniform(5.0, 20.0)]
    d["arm_turn"] = [rng.uniform(-40.0, -20.0), rng.uniform(-8.0, 0.0), rng.uniform(5.0, 15.0)]
    d["arm_release"] = [rng.uniform(-5.0, 10.0), rng.uniform(0.0, 8.0), rng.uniform(0.0, 8.0)]
    d["arm_follow"] = [rng.uniform(70.0, 100.0), rng.uniform(-25.0, -5.0), rng.uniform(20.0, 45.0)]
    # the axis across the circle, knee dip, up on the toes at release
    d["travel_m"] = rng.uniform(1.5, 2.1)
    d["travel_speeds"] = [rng.uniform(0.3, 0.6), rng.uniform(0.8, 1.0), 1.0, rng.uniform(0.6, 0.9),
                          rng.uniform(0.1, 0.3)]
    d["sideways_m"] = rng.uniform(-0.1, 0.1, 3)
    d["knee_dip_m"] = rng.uniform(0.04, 0.10)
    d["rise_release_m"] = rng.uniform(0.0, 0.05)
    # forearm roll (pronation +, deg): knots at its own pace
    d["roll_deg"] = rng.uniform(-30.0, 30.0, 6)
    d["sway"] = np.stack([band_limited_noise(rng, time_s, 0.1, 0.6, 4) for _ in range(3)], -1)
    d["sway_m"] = rng.uniform(0.0005, 0.0015)
    d["mount"], info = mounting_rotation(rng, rng.uniform(-40.0, 40.0))
    d.update(info)
    # starting guesses of the two calibrated scales (typical solutions over seeds)
    d["delivery_scale"] = 0.9 * (release_speed_mps / 25.0) ** 2.2
    d["entry_scale"] = 1.1 + 0.058 * max(0.0, 20.0 - release_speed_mps)
    d["tilt_release_deg"] = d["release_angle_target_deg"] - 3.0
    return d


def _body(d: dict) -> Body:
    sex = "female" if d["female"] else "male"
    table = DE_LEVA[sex]
    height, mass = d["body_height_m"], d["body_mass_kg"]
    l_upper, l_fore, l_hand = 0.186 * height, 0.146 * height, 0.05 * height  # wrist to MET3 ~ 0.05 H
    mu, cu, ru_s, ru_t, ru_l = table["upper"]
    mf, cf, rf_s, rf_t, rf_l = table["fore"]
    mh, ch, rh_s, rh_t, rh_l = table["hand"]
    m_up, m_fo, m_ha = mu / 100 * mass, mf / 100 * mass, mh / 100 * mass
    x_fo, x_ha = cf / 100 * l_fore, l_fore + ch / 100 * l_hand
    r_t_fo, r_t_ha = 0.5 * (rf_s + rf_t) / 100 * l_fore, 0.5 * (rh_s + rh_t) / 100 * l_hand
    disc_radius = 0.11 if not d["female"] else 0.09
    md = d["disc_mass_kg"]
    return Body(
        shoulder_radius_m=d["shoulder_radius_m"],
        upper_arm_m=l_upper,
        upper_mass_kg=m_up,
        upper_com_m=cu / 100 * l_upper,
        upper_inertia=(m_up * (ru_l / 100 * l_upper) ** 2, m_up * (ru_s / 100 * l_upper) ** 2,
                       m_up * (ru_t / 100 * l_upper) ** 2),
        forearm_m=l_fore,
        fore_mass_kg=m_fo + m_ha,
        fore_moment_kgm=m_fo * x_fo + m_ha * x_ha,
        fore_second_kgm2=m_fo * (x_fo ** 2 + r_t_fo ** 2) + m_ha * (x_ha ** 2 + r_t_ha ** 2),
        fore_long_kgm2=m_fo * (rf_l / 100 * l_fore) ** 2 + m_ha * (rh_l / 100 * l_hand) ** 2,
        disc_mass_kg=md,
        disc_x_m=l_fore + 0.6 * l_hand,  # the discus' centre under the palm
        disc_transverse_kgm2=0.25 * disc_radius ** 2,  # per kg: added as md * (...)
        disc_axial_kgm2=0.5 * disc_radius ** 2,
        trunk_inertia_kgm2=d["trunk_inertia_coeff"] * mass * height ** 2,
    )


def _blur_columns(t: np.ndarray, q: np.ndarray) -> np.ndarray:
    return np.stack([gaussian_blur(t, q[:, j], ANGLE_BLUR_S) for j in range(q.shape[1])], -1)


def _bump(t: np.ndarray, start: float, end: float) -> np.ndarray:
    """exp(1 - 1/(1 - x^2)) on [start, end]: C-infinity, exactly 0 outside, peak 1."""
    x = (2 * t - (start + end)) / (end - start)
    out = np.zeros_like(t)
    inside = np.abs(x) < 1
    out[inside] = np.exp(1 - 1 / (1 - x[inside] ** 2))
    return out


# --- the simulation ------------------------------------------------------------------------------


class _Simulation:
    def __init__(self, d: dict, time_s: np.ndarray):
        self.d = d
        self.t = time_s
        self.dt = float(time_s[1] - time_s[0])
        self.body = _body(d)
        tl = d["timeline"]
        self.i_start = int((tl.move_s - 0.12) / self.dt)
        end_s = min(tl.rest_s + 0.55, float(time_s[-1]) - 0.85)
        self.steps = int((end_s / self.dt - self.i_start) / NODE_STRIDE)
        self.half_times = time_s[self.i_start::NODE_STRIDE // 2][: 2 * self.steps + 1]
        self.step_s = NODE_STRIDE * self.dt
        self.limits = self._limits()

    # -- prescribed profiles (fine grid) --
    def frame(self):
        """Tilt of the shoulder plane (backwards; its shape is drawn, its size at release is
        calibrated) and sideways, and the axis' path across the circle, on the fine grid."""
        if getattr(self, "_frame_parts", None) is None:
            d, tl, t = self.d, self.d["timeline"], self.t
            frac = d["tilt_turn_frac"]
            tilt_shape = knot_profile(  # per radian of tilt at release
                t, [tl.windup_s, tl.entry_end_s, tl.single1_end_s, tl.single2_end_s, tl.release_s,
                    tl.release_s + 0.2, tl.follow_end_s, tl.rest_s],
                [0.0, 0.5 * frac, frac, 0.5 * (1 + frac), 1.0, 0.5, 0.25, 0.0])
            side = knot_profile(t, [tl.windup_s, tl.single1_end_s, tl.release_s, tl.follow_end_s,
                                    tl.rest_s], np.radians([0.0, *d["tilt_sideways_deg"], 0.0]))
            travel = progress_profile(
                t, [tl.windup_s, tl.entry_end_s, tl.single1_end_s, tl.flight_end_s,
                    tl.single2_end_s, tl.release_s, tl.release_s + 0.2],
                [0.0, *d["travel_speeds"], 0.0], d["travel_m"])
            x = travel - 0.55 * d["travel_m"]
            y = knot_profile(t, [tl.windup_s, tl.single1_end_s, tl.release_s, tl.follow_end_s],
                             [0.0, *d["sideways_m"]])
            dip = knot_profile(t, [tl.move_s, tl.windup_s, tl.entry_end_s, tl.single2_end_s,
                                   tl.release_s, tl.follow_end_s, tl.rest_s],
                               [0.0, 0.5, 1.0, 0.8, -d["rise_release_m"] / d["knee_dip_m"], 0.3, 0.0])
            z = 0.818 * d["body_height_m"] - d["knee_dip_m"] * dip  # shoulder height
            self._frame_parts = (tilt_shape, rot_x(side), np.stack([x, y, z], -1))
        tilt_shape, side_rot, origin = self._frame_parts
        beta = math.radians(self.d["tilt_release_deg"]) * tilt_shape
        return side_rot @ rot_y(-beta), origin

    def schedule(self) -> dict:
        d, tl, t, b = self.d, self.d["timeline"], self.t, self.body
        # the frame's travel and tilt are kinematic (see README): the chain's equations see a
        # fixed vertical axis, and gravity, held by the muscles at every joint
        n_fine = len(t)
        zero3 = np.zeros((n_fine, 3))
        g_world = np.tile([0.0, 0.0, -GRAVITY_MPS2], (n_fine, 1))
        omega, domega, g_true, g_eff = zero3, zero3, g_world, g_world

        rad = np.radians
        ext = tl.swing_extremes_s
        swing_vals = lambda front, back: [front if k % 2 == 0 else back for k in range(len(ext))]
        # trunk: plan for the swings only
        phi_ref = rad(knot_profile(
            t, [tl.move_s, *ext], [0.0, *swing_vals(d["swing_front_deg"], -d["windup_deg"])]))
        plan_t = [tl.move_s, *ext, tl.single1_end_s, tl.single2_end_s, tl.release_s,
                  tl.follow_end_s, tl.rest_s]
        refs = [phi_ref]
        for j in range(3):
            vals = [d["arm_rest"][j], *swing_vals(d["arm_swing_front"][j], d["arm_swing_back"][j]),
                    d["arm_turn"][j], d["arm_turn"][j], d["arm_release"][j], d["arm_follow"][j],
                    d["arm_rest"][j]]
            refs.append(rad(knot_profile(t, plan_t, vals)))

        # muscle stiffness: natural frequencies (Hz) per phase; damping ratio 0.7-1
        inert = self._joint_inertias()
        gain_t = [tl.move_s, tl.windup_s, tl.windup_s + 0.1, tl.single2_end_s, tl.release_s,
                  tl.release_s + 0.25, tl.follow_end_s, tl.rest_s]
        trunk_hz = knot_profile(t, gain_t, [2.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
        trunk_damp = knot_profile(t, gain_t, [0.9, 0.9, 0.0, 0.0, 0.0, 0.25, 0.8, 1.8])
        arm_hz = knot_profile(t, gain_t, [3.0, 3.0, 2.2, 1.8, 0.8, 1.2, 1.5, 3.0])
        # per unit of the joint's inertia (the EOM multiplies by M_jj): 1/s^2 and 1/s
        # the elbow is held firmer after release: the braked arm would otherwise whip the
        # forearm round it (a second, unwanted whip: > 2000 dps at 25 m/s)
        elbow_hz = knot_profile(t, gain_t, [3.0, 3.0, 2.2, 1.8, 1.2, 3.0, 3.0, 3.0])
        w_trunk = 2 * np.pi * trunk_hz
        w_arm = 2 * np.pi * arm_hz
        w_elbow = 2 * np.pi * elbow_hz
        stiff = [w_trunk ** 2, w_arm ** 2, w_arm ** 2, w_elbow ** 2]
        # the trunk's damping also works unstiffened: it stops the turn in the recovery
        # the arm's muscles brake it as soon as the discus is gone (damping ratio up within 80 ms)
        brake_t = [tl.move_s, tl.release_s, tl.release_s + 0.08, tl.follow_end_s, tl.rest_s]
        arm_zeta = knot_profile(t, brake_t, [0.9, 0.9, 3.0, 2.0, 1.0])
        elbow_zeta = knot_profile(t, brake_t, [0.9, 1.2, 4.0, 2.0, 1.0])
        damp = [2 * 0.8 * w_trunk + 12.0 * trunk_damp, 2 * arm_zeta * w_arm, 2 * arm_zeta * w_arm,
                2 * elbow_zeta * w_elbow]

        # torque bumps (N m), timed to the phases
        k = d["delivery_scale"]
        drive = self._entry_drive(inert)
        # the second single support's drive belongs to the delivery's effort: scaled with it
        trunk = drive * (_bump(t, tl.windup_s, tl.single1_end_s)
                         + k * d["second_single_drive"] * _bump(t, tl.flight_end_s, tl.single2_end_s + 0.06))
        sh_amp = k * 60.0 * b.upper_arm_m / 0.35 * (inert[1] / 1.5) * 8.0
        trunk_del = sh_amp * d["delivery_drive_share"] * 2.0
        # the delivery: the legs drive the trunk into the power position, then the blocking left
        # side brakes it while the shoulder adducts: the arm overtakes a slowing trunk
        trunk = trunk + trunk_del * (_bump(t, tl.single2_end_s - 0.12, tl.release_s - 0.1)
                                     - d["brake_share"] * _bump(t, tl.release_s - 0.15, tl.release_s + 0.08))
        # after release the shoulder muscles brake the arm through their damping (below), not a
        # torque pulse: a pulse strong enough to matter swings the arm back into its stop
        shoulder = sh_amp * _bump(t, tl.single2_end_s - 0.02, tl.release_s + 0.02)
        zero = np.zeros_like(t)
        bumps = [trunk, shoulder, zero, zero]

        half = slice(self.i_start, None, NODE_STRIDE // 2)
        n = 2 * self.steps + 1
        take = lambda a: a[half][:n].tolist()
        take3 = lambda a: [tuple(r) for r in a[half][:n].tolist()]
        self.refs_fine = refs
        return {
            "omega": take3(omega), "domega": take3(domega), "g_eff": take3(g_eff),
            "g_true": take3(g_true), "gravity_hold": [1.0] * n,
            "ref": [take(r) for r in refs], "stiff": [take(s) for s in stiff],
            "damp": [take(s) for s in damp], "bump": [take(bm) for bm in bumps],
        }

    def _joint_inertias(self) -> list[float]:
        b = self.body
        m2 = b.fore_mass_kg + b.disc_mass_kg
        x2 = (b.fore_moment_kgm + b.disc_mass_kg * b.disc_x_m) / m2
        second_elbow = b.fore_second_kgm2 + b.disc_mass_kg * (b.disc_x_m ** 2 + b.disc_transverse_kgm2)
        shoulder = (b.upper_mass_kg * b.upper_com_m ** 2 + b.upper_inertia[1] + second_elbow
                    + 2 * m2 * x2 * b.upper_arm_m + m2 * b.upper_arm_m ** 2)
        reach = b.shoulder_radius_m
        axis = b.trunk_inertia_kgm2 + shoulder + (b.upper_mass_kg + m2) * reach ** 2 + 2 * reach * (
            b.upper_mass_kg * b.upper_com_m + m2 * (b.upper_arm_m + x2))
        self.axis_inertia = axis
        return [axis, shoulder, shoulder, second_elbow]

    def _entry_drive(self, inert) -> float:
        """Peak entry torque giving the mid-turn hand speed: L = I_axis v / r over the bump."""
        d, tl, b = self.d, self.d["timeline"], self.body
        r_hand = b.shoulder_radius_m + 0.9 * (b.upper_arm_m + b.forearm_m)
        momentum = inert[0] * d["mid_speed_mps"] / r_hand
        return self.d["entry_scale"] * momentum / (0.5 * (tl.single1_end_s - tl.windup_s) * BUMP_AREA)

    def _limits(self):
        """Passive ranges (rad) per arm joint: (low, high, width, stiffness, damping)."""
        inert = self._joint_inertias()
        out = [None]
        for name, (lo, hi) in LIMITS_DEG.items():
            w_lim = 2 * np.pi * LIMIT_HZ[name]
            out.append((math.radians(lo), math.radians(hi), math.radians(LIMIT_WIDTH_DEG[name]),
                        w_lim ** 2, 2 * 0.5 * w_lim))  # per unit of inertia, as the muscles
        return out

    # -- runs --
    def _rest_state(self):
        d = self.d
        return (0.0, *np.radians(d["arm_rest"]).tolist(), 0.0, 0.0, 0.0, 0.0)

    def _chain(self) -> Chain:
        return Chain(self.body, self.schedule(), self.limits, self.step_s)

    def _release_watch(self) -> int:
        tl = self.d["timeline"]
        return int(round((tl.single2_end_s - self.half_times[0]) / (0.5 * self.step_s)))

    def _along(self) -> float:
        return self.body.forearm_m - self.d["sensor_proximal_m"]

    def calibrate(self, target_mps: float):
        """Delivery scale (peak speed) and entry drive (mid-turn speed) by Broyden, re-integrating
        from just before the wind-up; then the tilt at release (release angle) and the heading
        (release along +x), which are kinematic and need no re-integration."""
        d, tl = self.d, self.d["timeline"]
        self.save_node = int((tl.windup_s - 0.05 - self.half_times[0]) / self.step_s)
        prefix, prefix_acc = integrate(self._chain(), self._rest_state(), 0, self.save_node)
        self.prefix, self.prefix_acc = prefix, prefix_acc[:-1]
        steps = int((tl.release_s + 0.14 - self.half_times[0]) / self.step_s) - self.save_node
        # x = (log delivery scale, log entry drive) -> F = (log peak / target, log mid / target)
        x = np.log([d["delivery_scale"], d["entry_scale"]])
        jac = np.array([[0.5, 0.3], [0.0, 0.8]])
        max_step = np.array([0.6, 0.4])
        prev = None
        for it in range(MAX_CALIBRATION_RUNS):
            d["delivery_scale"], d["entry_scale"] = float(math.exp(x[0])), float(math.exp(x[1]))
            self._run_from_save(steps)
            peak, mid = self._measure_window()
            d["calibration_iterations"] = float(it + 1)
            f = np.array([math.log(peak / target_mps), math.log(mid / d["mid_speed_mps"])])
            if abs(f[0]) < SPEED_TOLERANCE and abs(f[1]) < 0.1:
                break
            if prev is not None:
                dx, df = x - prev[0], f - prev[1]
                if dx @ dx > 0:
                    jac = jac + np.outer(df - jac @ dx, dx) / (dx @ dx)
            try:
                step = -np.linalg.solve(jac, f)
            except np.linalg.LinAlgError:
                step = -f / np.diag(jac)
            prev = (x.copy(), f)
            x = np.clip(x + np.clip(step, -max_step, max_step), np.log([0.03, 0.5]), np.log([3.0, 3.0]))

    def _run_from_save(self, steps: int):
        chain = self._chain()
        chain.release_ramp_steps = max(1, int(round(RELEASE_RAMP_S / (0.5 * self.step_s))))
        st, ac = integrate(chain, self.prefix[-1], 2 * self.save_node, steps, self._release_watch(), self._along())
        self.chain, self.states, self.accels = chain, self.prefix[:-1] + st, self.prefix_acc + ac

    def _align(self, q: np.ndarray, sl: slice, search_from: int = 0):
        """Heading and release tilt: the frame's kinematics, fitted to the integrated chain.

        The heading turns the chain (about the vertical) so the release velocity is along +x;
        the tilt at release is a fixed point on the release angle. Returns the world track and
        the release index within sl.
        """
        d = self.d
        self.align_rad = 0.0
        self.frame_fine, self.origin_fine = self.frame()
        for _ in range(6):
            pos, rot = sensor_track(self, q, sl)
            v = np.gradient(pos, self.dt, axis=0)
            speed = np.linalg.norm(v, axis=1)
            lo = max(search_from, 3 * NODE_STRIDE)
            i = lo + int(np.argmax(speed[lo:-3 * NODE_STRIDE]))
            azimuth = math.atan2(v[i, 1], v[i, 0])
            angle = math.degrees(math.atan2(v[i, 2], math.hypot(v[i, 0], v[i, 1])))
            err = d["release_angle_target_deg"] - angle
            if abs(azimuth) < 1e-3 and abs(err) < 0.2:
                break
            self.align_rad += azimuth
            if abs(err) >= 0.2:
                d["tilt_release_deg"] = float(np.clip(d["tilt_release_deg"] + err, 10.0, 50.0))
                self.frame_fine, self.origin_fine = self.frame()
        return pos, rot, i, speed

    def _measure_window(self):
        """Peak sensor speed in the delivery, and the mean speed over mid-turn (+-0.1 s)
        relative to the travelling axis: the world speed there depends on the fitted heading
        (the travel adds or subtracts ~1.5 m/s), which jumps where two speed peaks compete."""
        q, sl = self._q_window(self.save_node)
        tl = self.d["timeline"]
        delivery_from = int((tl.single2_end_s - 0.15) / self.dt) - sl.start
        mid = int(0.5 * (tl.windup_s + tl.release_s) / self.dt) - sl.start
        half = int(0.1 / self.dt)
        lo, hi = mid - half - 1, mid + half + 1
        pos_axis, _ = sensor_track(self, q[lo:hi], slice(sl.start + lo, sl.start + hi), axis_frame=True)
        mid_speed = float(np.linalg.norm(np.diff(pos_axis, axis=0), axis=1).mean() / self.dt)
        _, _, i, speed = self._align(q, sl, delivery_from)
        return float(speed[i]), mid_speed

    def _q_window(self, first_node: int):
        states = np.array(self.states)
        accels = np.array(self.accels)
        q = quintic_resample(states[first_node:], accels[first_node:], self.step_s, NODE_STRIDE)
        q = _blur_columns(self.t[: len(q)], q)
        lo = self.i_start + first_node * NODE_STRIDE
        return q, slice(lo, lo + len(q))

    def finish(self):
        """Integrate the rest, resample, blend into stillness, and place the sensor."""
        chain = self.chain
        node0 = len(self.states) - 1
        st, ac = integrate(chain, self.states[node0], 2 * node0, self.steps - node0)
        self.states = self.states[:node0] + st
        self.accels = self.accels[:node0] + ac
        states = np.array(self.states)
        accels = np.array(self.accels)
        q_nodes = quintic_resample(states, accels, self.step_s, NODE_STRIDE)
        n = len(self.t)
        q = np.empty((n, 4))
        lo = self.i_start
        hi = lo + len(q_nodes)
        q[:lo] = states[0, :4]
        q[lo:hi] = q_nodes
        q[hi:] = q_nodes[-1]
        # settle: blend the last 0.3 s of the integration into its final pose (a prescribed
        # come-to-rest; the damped recovery has already all but stopped there)
        t_end = self.t[hi - 1]
        blend = 1 - smooth_window(self.t, -1.0, t_end - 0.05, 0.3)
        q = q + blend[:, None] * (q_nodes[-1] - q)
        q = _blur_columns(self.t, q)
        self.q_full = q
        delivery_from = int((self.d["timeline"].single2_end_s - 0.15) / self.dt)
        position, rotation, i_rel, _ = self._align(q, slice(0, n), delivery_from)
        self.release_index_fine = i_rel
        return position, rotation, float(self.t[i_rel])

    def _radius_at(self, i: int) -> float:
        """The sensor's distance from the spin axis (in the chain's own frame) at sample i."""
        p_axis, _ = sensor_track(self, self.q_full[i:i + 1], slice(i, i + 1), axis_frame=True)
        return float(np.hypot(p_axis[0, 0], p_axis[0, 1]))

    def params(self, position: np.ndarray, release_s: float) -> dict[str, float]:
        d, tl, t = self.d, self.d["timeline"], self.t
        v = np.gradient(position, self.dt, axis=0)
        i = self.release_index_fine
        turn = (t > tl.windup_s) & (t < release_s)
        q = self.q_full
        rates = np.gradient(q, self.dt, axis=0)
        turn_idx = np.flatnonzero(turn)
        out = {k: float(v_) for k, v_ in d.items() if np.isscalar(v_) and not k.startswith("_")}
        b = self.body
        out.update(
            peak_speed_mps=float(np.linalg.norm(v, axis=1).max()),
            release_angle_deg=float(math.degrees(math.atan2(v[i, 2], math.hypot(v[i, 0], v[i, 1])))),
            release_height_m=float(position[i, 2]),
            low_point_height_m=float(position[turn, 2].min()),
            # from the most wound-up instant (the plan's wind-up time, give or take the lag)
            trunk_turn_deg=float(math.degrees(q[i, 0] - q[(t > tl.windup_s - 0.4) & (t < release_s), 0].min())),
            trunk_rate_release_dps=float(math.degrees(rates[i, 0])),
            trunk_rate_peak_dps=float(math.degrees(rates[turn_idx, 0].max())),
            trunk_rate_peak_s=float(t[turn_idx][int(np.argmax(rates[turn_idx, 0]))]),
            shoulder_horizontal_rate_release_dps=float(math.degrees(rates[i, 1])),
            radius_release_m=self._radius_at(i),
            windup_reached_deg=float(-math.degrees(q[(t > tl.move_s) & (t < tl.windup_s + 0.4), 0].min())),
            upper_arm_m=b.upper_arm_m, forearm_m=b.forearm_m,
            trunk_inertia_kgm2=b.trunk_inertia_kgm2,
            entry_drive_peak_nm=float(self._entry_drive(self._joint_inertias())),
        )
        for j, name in enumerate(("shoulder_horizontal", "shoulder_elevation", "elbow_flexion")):
            out[f"{name}_min_deg"] = float(np.degrees(q[:, j + 1].min()))
            out[f"{name}_max_deg"] = float(np.degrees(q[:, j + 1].max()))
        return out

"""Equations of motion of the torque_chain thrower, and their fixed-step RK4 integration.

Four generalised coordinates q = (phi, th1, th2, th3), all in radians:
  phi  the trunk (shoulders) turning about the spin axis z_A,
  th1  shoulder horizontal angle of the upper arm off the trunk's radial line (+ = ahead, across
       the chest; - = lagging behind, horizontal abduction),
  th2  shoulder elevation out of the shoulder plane (0 = shoulder height, - = arm lowered),
  th3  elbow flexion in the upper arm's own plane (+ = hand ahead; 0 = straight).
Frame A is the shoulder plane: origin on the spin axis at shoulder height, z_A the spin axis.
The equations allow A to move (a frame acceleration folded into an effective gravity, and the
Omega / dOmega/dt terms of the absolute accelerations), but torque_chain passes a fixed A (its
travel and tilt are kinematic, see torque_chain.py), so those terms are zero there and only the
fixed-frame equations are tested (energy conservation, in the tests).

Bodies: the trunk (its inertia about the spin axis only: a symmetric top on that axis, so the tilt
adds nothing to its equation), the upper arm, and the forearm + hand + discus as one body whose
discus mass fades out smoothly after release. Equations by the projected Newton-Euler (Kane)
form: M(q) qdd = tau - c(q, qd, t), with M = sum m Jv'Jv + Jw' I Jw and c the generalised
inertia and gravity forces at qdd = 0. Written in plain floats: a numpy call per 3-vector costs
more than the arithmetic, and RK4 calls this ~6000 times per throw.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

HALF_PI = 0.5 * math.pi


@dataclass
class Body:
    """Inertial parameters of the chain (SI), drawn per thrower."""

    shoulder_radius_m: float  # right shoulder joint from the spin axis
    upper_arm_m: float
    upper_mass_kg: float
    upper_com_m: float  # from the shoulder
    upper_inertia: tuple[float, float, float]  # about its COM: long axis, the two transverse
    forearm_m: float  # elbow to wrist
    fore_mass_kg: float  # forearm + hand, without the discus
    fore_moment_kgm: float  # first moment of forearm + hand about the elbow, along the forearm
    fore_second_kgm2: float  # transverse second moment about the elbow (own inertia included)
    fore_long_kgm2: float  # about the forearm's long axis
    disc_mass_kg: float
    disc_x_m: float  # discus centre beyond the elbow, along the forearm
    disc_transverse_kgm2: float  # discus' own inertia about a diameter
    disc_axial_kgm2: float
    trunk_inertia_kgm2: float  # body minus the right arm, about the spin axis


def _smoothstep(x: float) -> float:
    """C-infinity step: 0 for x <= 0, 1 for x >= 1, every derivative 0 at both ends."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    a = math.exp(-1.0 / x)
    return a / (a + math.exp(-1.0 / (1.0 - x)))


class Chain:
    """The EOM with its schedule: prescribed profiles sampled every half RK4 step."""

    def __init__(self, body: Body, schedule: dict, limits: list, step_s: float):
        self.b = body
        self.s = schedule  # lists indexed by half step: see torque_chain.py
        self.limits = limits  # per arm joint: (low, high, width, stiffness, damping) or None
        self.step_s = step_s
        self.release_index = None  # half-step index where the discus starts to leave
        self.release_ramp_steps = 1  # half steps over which it leaves

    def disc_mass(self, i: int) -> float:
        if self.release_index is None or i <= self.release_index:
            return self.b.disc_mass_kg
        x = (i - self.release_index) / self.release_ramp_steps
        if x >= 1.0:
            return 0.0
        return self.b.disc_mass_kg * (1.0 - _smoothstep(x))

    def kinematics(self, q, md: float):
        """Frames, points and Jacobian columns (A coordinates) of the two arm bodies."""
        b = self.b
        phi, t1, t2, t3 = q
        psi = phi - HALF_PI + t1
        cp, sp = math.cos(psi), math.sin(psi)
        c2, s2 = math.cos(t2), math.sin(t2)
        c3, s3 = math.cos(t3), math.sin(t3)
        u = (c2 * cp, c2 * sp, s2)
        h = (-sp, cp, 0.0)
        w = (-s2 * cp, -s2 * sp, c2)
        f = (c3 * u[0] + s3 * h[0], c3 * u[1] + s3 * h[1], c3 * u[2])
        g = (-s3 * u[0] + c3 * h[0], -s3 * u[1] + c3 * h[1], -s3 * u[2])
        ds = b.shoulder_radius_m
        sx, sy = ds * math.sin(phi), -ds * math.cos(phi)
        m2 = b.fore_mass_kg + md
        x2 = (b.fore_moment_kgm + md * b.disc_x_m) / m2  # composite COM beyond the elbow
        return dict(u=u, h=h, w=w, f=f, g=g, S=(sx, sy, 0.0), m2=m2, x2=x2,
                    c2=c2, s2=s2, c3=c3, s3=s3, cp=cp, sp=sp)

    def accel(self, state, i: int) -> list[float]:
        """qdd at half-step index i: M qdd = tau - c."""
        b, s = self.b, self.s
        q = state[:4]
        qd = state[4:]
        md = self.disc_mass(i)
        k = self.kinematics(q, md)
        u, h, w, f, g = k["u"], k["h"], k["w"], k["f"], k["g"]
        sx, sy, _ = k["S"]
        cp, sp, c2, s2, c3, s3 = k["cp"], k["sp"], k["c2"], k["s2"], k["c3"], k["s3"]
        m1, m2, x2 = b.upper_mass_kg, k["m2"], k["x2"]
        c1, l1 = b.upper_com_m, b.upper_arm_m
        dphi, dt1, dt2, dt3 = qd
        dpsi = dphi + dt1

        # COM positions
        p1 = (sx + c1 * u[0], sy + c1 * u[1], c1 * u[2])
        ex, ey, ez = sx + l1 * u[0], sy + l1 * u[1], l1 * u[2]
        p2 = (ex + x2 * f[0], ey + x2 * f[1], ez + x2 * f[2])
        # linear Jacobian columns (phi, th1, th2, th3) of the COMs
        r1 = (p1[0] - sx, p1[1] - sy, p1[2])
        r2 = (p2[0] - sx, p2[1] - sy, p2[2])
        jv1 = ((-p1[1], p1[0], 0.0), (-r1[1], r1[0], 0.0),
               (-cp * r1[2], -sp * r1[2], sp * r1[1] + cp * r1[0]), (0.0, 0.0, 0.0))
        jv2 = ((-p2[1], p2[0], 0.0), (-r2[1], r2[0], 0.0),
               (-cp * r2[2], -sp * r2[2], sp * r2[1] + cp * r2[0]),
               (x2 * g[0], x2 * g[1], x2 * g[2]))
        # angular Jacobian columns in each body's own frame: body 1 (u, h, w), body 2 (f, g, w)
        jw1 = ((s2, 0.0, c2), (s2, 0.0, c2), (0.0, -1.0, 0.0), (0.0, 0.0, 0.0))
        jw2 = ((c3 * s2, -s3 * s2, c2), (c3 * s2, -s3 * s2, c2), (-s3, -c3, 0.0), (0.0, 0.0, 1.0))
        i1 = b.upper_inertia
        it2 = b.fore_second_kgm2 + md * (b.disc_x_m ** 2 + b.disc_transverse_kgm2) - m2 * x2 * x2
        i2 = (b.fore_long_kgm2 + md * b.disc_axial_kgm2, it2, it2)

        mm = [[0.0] * 4 for _ in range(4)]
        for a in range(4):
            for c in range(a, 4):
                va1, vc1, va2, vc2 = jv1[a], jv1[c], jv2[a], jv2[c]
                wa1, wc1, wa2, wc2 = jw1[a], jw1[c], jw2[a], jw2[c]
                val = (m1 * (va1[0] * vc1[0] + va1[1] * vc1[1] + va1[2] * vc1[2])
                       + m2 * (va2[0] * vc2[0] + va2[1] * vc2[1] + va2[2] * vc2[2])
                       + i1[0] * wa1[0] * wc1[0] + i1[1] * wa1[1] * wc1[1] + i1[2] * wa1[2] * wc1[2]
                       + i2[0] * wa2[0] * wc2[0] + i2[1] * wa2[1] * wc2[1] + i2[2] * wa2[2] * wc2[2])
                mm[a][c] = val
                mm[c][a] = val
        mm[0][0] += b.trunk_inertia_kgm2

        # relative (frame A) velocities and bias accelerations (qdd = 0)
        om1 = (dt2 * sp, -dt2 * cp, dpsi)  # dpsi z - dt2 h
        om2 = (om1[0] + dt3 * w[0], om1[1] + dt3 * w[1], om1[2] + dt3 * w[2])
        al1 = (dt2 * dpsi * cp, dt2 * dpsi * sp, 0.0)  # -dt2 dh/dt
        ow = _cross(om1, w)
        al2 = (al1[0] + dt3 * ow[0], al1[1] + dt3 * ow[1], al1[2] + dt3 * ow[2])
        a_s = (-dphi * dphi * sx, -dphi * dphi * sy, 0.0)
        a1 = _add3(a_s, _cross(al1, r1), _cross(om1, _cross(om1, r1)))
        re = (l1 * u[0], l1 * u[1], l1 * u[2])
        a_e = _add3(a_s, _cross(al1, re), _cross(om1, _cross(om1, re)))
        rf = (x2 * f[0], x2 * f[1], x2 * f[2])
        a2 = _add3(a_e, _cross(al2, rf), _cross(om2, _cross(om2, rf)))
        v1 = _jq(jv1, qd)
        v2 = _jq(jv2, qd)

        # the moving frame: Omega, dOmega/dt and the effective gravity (gravity - frame accel.)
        om_f = s["omega"][i]
        dom_f = s["domega"][i]
        g_eff = s["g_eff"][i]
        g_true = s["g_true"][i]
        a1 = _frame_accel(a1, p1, v1, om_f, dom_f)
        a2 = _frame_accel(a2, p2, v2, om_f, dom_f)
        f1 = (m1 * (a1[0] - g_eff[0]), m1 * (a1[1] - g_eff[1]), m1 * (a1[2] - g_eff[2]))
        f2 = (m2 * (a2[0] - g_eff[0]), m2 * (a2[1] - g_eff[1]), m2 * (a2[2] - g_eff[2]))
        # absolute angular velocity / bias angular acceleration, into the body frames
        w1a = _add2(om_f, om1)
        w2a = _add2(om_f, om2)
        al1a = _add3(al1, dom_f, _cross(om_f, om1))
        al2a = _add3(al2, dom_f, _cross(om_f, om2))
        t1b = _euler(i1, _in_frame(w1a, u, h, w), _in_frame(al1a, u, h, w))
        t2b = _euler(i2, _in_frame(w2a, f, g, w), _in_frame(al2a, f, g, w))

        # generalised forces: joint torques (plan + muscle stiffness + limits), and gravity held
        # by the muscles at every joint, the legs included (about the tilted spin axis the arm's
        # weight would otherwise speed the turn up on the way down and brake it on the way up)
        # muscle stiffness and damping (and the passive limits) come per unit of the joint's
        # own current inertia M_jj: the same natural frequency and damping ratio whatever the
        # posture (a hanging arm has a fifth of the horizontal arm's inertia about the vertical)
        tau = [0.0] * 4
        for j in range(4):
            tau[j] = (s["bump"][j][i] + mm[j][j] * (s["stiff"][j][i] * (s["ref"][j][i] - q[j])
                                                   - s["damp"][j][i] * qd[j]))
        for j in range(4):
            gq = (m1 * _dot(jv1[j], g_true) + m2 * _dot(jv2[j], g_true))
            tau[j] -= gq * s["gravity_hold"][i]
        for j in (1, 2, 3):
            lim = self.limits[j]
            if lim is not None:
                tau[j] += mm[j][j] * _limit_torque(q[j], qd[j], lim)
        rhs = [tau[j] - (_dot(jv1[j], f1) + _dot(jv2[j], f2) + _dot(jw1[j], t1b) + _dot(jw2[j], t2b))
               for j in range(4)]
        rhs[0] -= b.trunk_inertia_kgm2 * dom_f[2]  # the trunk, a symmetric top on z_A
        return _solve4(mm, rhs)

    def point_velocity(self, state, i: int, along_forearm_m: float):
        """Velocity in A (relative to the travelling origin, with Omega) of a forearm point."""
        q, qd = state[:4], state[4:]
        k = self.kinematics(q, self.disc_mass(i))
        u, h, w, f = k["u"], k["h"], k["w"], k["f"]
        sx, sy, _ = k["S"]
        cp, sp = k["cp"], k["sp"]
        l1 = self.b.upper_arm_m
        p = (sx + l1 * u[0] + along_forearm_m * f[0], sy + l1 * u[1] + along_forearm_m * f[1],
             l1 * u[2] + along_forearm_m * f[2])
        r = (p[0] - sx, p[1] - sy, p[2])
        ge = (along_forearm_m * (w[1] * f[2] - w[2] * f[1]), along_forearm_m * (w[2] * f[0] - w[0] * f[2]),
              along_forearm_m * (w[0] * f[1] - w[1] * f[0]))
        jv = ((-p[1], p[0], 0.0), (-r[1], r[0], 0.0), (-cp * r[2], -sp * r[2], sp * r[1] + cp * r[0]), ge)
        v = _jq(jv, qd)
        return _add2(v, _cross(self.s["omega"][i], p))


def _limit_torque(x: float, xd: float, lim) -> float:
    """Passive joint limit at each end of the range: a spring whose stiffness fades in over
    `width` past the limit (x S(x), C-infinity, exactly 0 inside the range) and a damper switched
    in by the same step."""
    low, high, width, stiffness, damping = lim
    over = (x - high) / width
    under = (low - x) / width
    torque = 0.0
    if over > 0.0:
        step = _smoothstep(over)
        torque -= stiffness * width * over * step + damping * step * xd
    if under > 0.0:
        step = _smoothstep(under)
        torque += stiffness * width * under * step - damping * step * xd
    return torque


def _frame_accel(a_rel, p, v_rel, om, dom):
    """Absolute acceleration of a point from its frame-A one: + dOm x p + Om x (Om x p) + 2 Om x v."""
    t1 = _cross(dom, p)
    t2 = _cross(om, _cross(om, p))
    t3 = _cross(om, v_rel)
    return (a_rel[0] + t1[0] + t2[0] + 2 * t3[0], a_rel[1] + t1[1] + t2[1] + 2 * t3[1],
            a_rel[2] + t1[2] + t2[2] + 2 * t3[2])


def _euler(inertia, om, al):
    """I alpha + omega x I omega in the body's principal frame."""
    iw = (inertia[0] * om[0], inertia[1] * om[1], inertia[2] * om[2])
    c = _cross(om, iw)
    return (inertia[0] * al[0] + c[0], inertia[1] * al[1] + c[1], inertia[2] * al[2] + c[2])


def _in_frame(v, e0, e1, e2):
    return (_dot(v, e0), _dot(v, e1), _dot(v, e2))


def _jq(cols, qd):
    return (cols[0][0] * qd[0] + cols[1][0] * qd[1] + cols[2][0] * qd[2] + cols[3][0] * qd[3],
            cols[0][1] * qd[0] + cols[1][1] * qd[1] + cols[2][1] * qd[2] + cols[3][1] * qd[3],
            cols[0][2] * qd[0] + cols[1][2] * qd[1] + cols[2][2] * qd[2] + cols[3][2] * qd[3])


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _dot(a, b) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _add2(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def _add3(a, b, c):
    return (a[0] + b[0] + c[0], a[1] + b[1] + c[1], a[2] + b[2] + c[2])


def _solve4(m, r) -> list[float]:
    """Gaussian elimination without pivoting: M is symmetric positive definite."""
    a = [row[:] + [r[i]] for i, row in enumerate(m)]
    for col in range(4):
        piv = a[col][col]
        for row in range(col + 1, 4):
            fac = a[row][col] / piv
            if fac != 0.0:
                ar, ac = a[row], a[col]
                for k in range(col, 5):
                    ar[k] -= fac * ac[k]
    x = [0.0] * 4
    for row in range(3, -1, -1):
        acc = a[row][4]
        for k in range(row + 1, 4):
            acc -= a[row][k] * x[k]
        x[row] = acc / a[row][row]
    return x


def integrate(chain: Chain, state0, first_half_index: int, steps: int, release_after_index=None,
              release_along_m: float = 0.0):
    """Fixed-step RK4 from half-step index first_half_index (a node), `steps` steps.

    Returns node states and node accelerations (for the C2 quintic resampling). If
    release_after_index is given, watches the forearm point's speed from there and lets the discus
    go (chain.release_index) one node after its first local maximum.
    """
    hstep = chain.step_s
    y = list(state0)
    states = [tuple(y)]
    accels = []
    prev_speed = -1.0
    for n in range(steps):
        i = first_half_index + 2 * n
        k1 = chain.accel(y, i)
        accels.append(tuple(k1))
        y2 = [y[j] + 0.5 * hstep * y[4 + j] for j in range(4)] + [y[4 + j] + 0.5 * hstep * k1[j] for j in range(4)]
        k2 = chain.accel(y2, i + 1)
        y3 = [y[j] + 0.5 * hstep * y2[4 + j] for j in range(4)] + [y[4 + j] + 0.5 * hstep * k2[j] for j in range(4)]
        k3 = chain.accel(y3, i + 1)
        y4 = [y[j] + hstep * y3[4 + j] for j in range(4)] + [y[4 + j] + hstep * k3[j] for j in range(4)]
        k4 = chain.accel(y4, i + 2)
        y = ([y[j] + hstep / 6 * (y[4 + j] + 2 * y2[4 + j] + 2 * y3[4 + j] + y4[4 + j]) for j in range(4)]
             + [y[4 + j] + hstep / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]) for j in range(4)])
        states.append(tuple(y))
        if release_after_index is not None and chain.release_index is None and i + 2 >= release_after_index:
            v = chain.point_velocity(y, i + 2, release_along_m)
            speed = math.sqrt(_dot(v, v))
            if speed < prev_speed:
                chain.release_index = i + 2
            prev_speed = speed
    accels.append(tuple(chain.accel(y, first_half_index + 2 * steps)))
    return states, accels

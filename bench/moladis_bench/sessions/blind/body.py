"""The athlete as a kinematic chain, and the true signals at the wrist sensor.

Earth frame: x, y horizontal, z up (the throwing direction is +x, the ring centre the origin).
Chain (built for a right-handed thrower; a left-handed one is its mirror image in y):
  hip      = (bx, by, hip_z)
  R_trunk  = Rz(yaw) Ry(bend)                   trunk heading and forward bend
  shoulder = hip + R_trunk (0, -shoulder_off, trunk_len)   the throwing (right) shoulder
  R_upper  = R_trunk Rz(arm_az) Ry(-arm_el) Rx(humeral)    upper arm along its x axis
  elbow    = shoulder + R_upper (upper_len, 0, 0)
  R_fore   = R_upper Ry(-elbow_flex) Rx(pronation)         forearm along its x axis
  sensor   = elbow + R_fore (fore_len, 0, 0)
  R_sensor = R_fore R_mount                                 how the band sits on the wrist
True specific force f = R_sensor^T (a - g), g = (0, 0, -9.80665) m/s^2; angular rate in the sensor
frame from R^T dR/dt. Both by central differences of the closed-form pose with h = 0.1 ms
(truncation error below 1e-3 m/s^2 at 26 m/s, rounding below 1e-5 m/s^2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from scipy.special import ndtr

from .channels import WINDOW_SIGMAS, Channel

GRAVITY_MPS2 = 9.80665
FD_STEP_S = 1e-4
CHANNEL_NAMES = ("bx", "by", "hip_z", "yaw", "bend", "shoulder_off", "arm_az", "arm_el",
                 "humeral", "elbow_flex", "pronation")
MIRROR_Y = np.diag([1.0, -1.0, 1.0])
PLANE_CAP_SHARPNESS = 4.0  # 1/rad


@dataclass(frozen=True)
class Athlete:
    height_m: float
    hip_height_m: float  # standing
    trunk_len_m: float  # hip to shoulder height
    upper_len_m: float  # shoulder to elbow
    fore_len_m: float  # elbow to the sensor on the wrist
    shoulder_half_width_m: float  # trunk axis to shoulder when standing
    left_handed: bool

    @staticmethod
    def draw(rng: np.random.Generator, left_handed: bool) -> "Athlete":
        height = float(rng.uniform(1.76, 2.02))
        return Athlete(height_m=height, hip_height_m=0.52 * height, trunk_len_m=0.30 * height,
                       upper_len_m=0.186 * height, fore_len_m=0.150 * height,
                       shoulder_half_width_m=0.115 * height, left_handed=left_handed)

    @property
    def arm_len_m(self) -> float:
        return self.upper_len_m + self.fore_len_m


def rot_x(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([o, z, z], -1), np.stack([z, c, -s], -1),
                     np.stack([z, s, c], -1)], -2)


def rot_y(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([c, z, s], -1), np.stack([z, o, z], -1),
                     np.stack([-s, z, c], -1)], -2)


def rot_z(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1),
                     np.stack([z, z, o], -1)], -2)


@dataclass(frozen=True)
class DeliveryPlane:
    t_on: float  # window half open, s
    s_on: float
    t_off: float
    s_off: float
    psi_release: float  # hand azimuth (yaw + arm azimuth) at release, rad
    el_release: float  # arm elevation at release, rad
    el_gain: float  # elevation swing with azimuth, rad (sets the launch angle)
    cap_rad: float = 0.5  # azimuth past release where the hand stops rising, rad


class Body:
    """Channels of one athlete's session plus the fixed mounting of the sensor."""

    def __init__(self, athlete: Athlete, mount: np.ndarray, start: dict[str, float]):
        self.athlete = athlete
        self.mount = np.asarray(mount, dtype=float)
        self.ch = {name: Channel(name, float(start[name])) for name in CHANNEL_NAMES}
        self.planes: list[DeliveryPlane] = []

    def mark(self) -> dict:
        return {"planes": len(self.planes), **{name: c.mark() for name, c in self.ch.items()}}

    def rollback(self, mark: dict) -> None:
        del self.planes[mark["planes"]:]
        for name, m in mark.items():
            if name != "planes":
                self.ch[name].rollback(m)

    def _arm_elevation(self, t: np.ndarray, v: dict[str, np.ndarray]) -> np.ndarray:
        """During a delivery the hand runs in a plane tilted by the launch angle: the elevation
        follows the hand's azimuth (yaw + arm azimuth), blended in and out by a smooth window."""
        el = v["arm_el"]
        for pl in self.planes:
            lo = pl.t_on - WINDOW_SIGMAS * pl.s_on
            hi = pl.t_off + WINDOW_SIGMAS * pl.s_off
            sel = (t >= lo) & (t <= hi)
            if not sel.any():
                continue
            tt = t[sel]
            w = ndtr((tt - pl.t_on) / pl.s_on) - ndtr((tt - pl.t_off) / pl.s_off)
            x = v["yaw"][sel] + v["arm_az"][sel] - pl.psi_release
            # Past release the rise levels off (a smooth minimum of x and the cap).
            capped = pl.cap_rad - np.logaddexp(0.0, PLANE_CAP_SHARPNESS * (pl.cap_rad - x)) \
                / PLANE_CAP_SHARPNESS
            plane = pl.el_release + pl.el_gain * np.sin(capped)
            el = el.copy() if el is v["arm_el"] else el
            el[sel] = el[sel] + w * (plane - el[sel])
        return el

    def pose(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Sensor position (n, 3) in m and orientation sensor->earth (n, 3, 3) at times t."""
        t = np.asarray(t, dtype=float).ravel()
        v = {name: c(t) for name, c in self.ch.items()}
        v["arm_el"] = self._arm_elevation(t, v)
        a = self.athlete
        r_trunk = rot_z(v["yaw"]) @ rot_y(v["bend"])
        hip = np.stack([v["bx"], v["by"], v["hip_z"]], -1)
        off = np.stack([np.zeros_like(t), -v["shoulder_off"], np.full_like(t, a.trunk_len_m)], -1)
        shoulder = hip + np.einsum("nij,nj->ni", r_trunk, off)
        r_upper = r_trunk @ rot_z(v["arm_az"]) @ rot_y(-v["arm_el"]) @ rot_x(v["humeral"])
        elbow = shoulder + a.upper_len_m * r_upper[:, :, 0]
        r_fore = r_upper @ rot_y(-v["elbow_flex"]) @ rot_x(v["pronation"])
        pos = elbow + a.fore_len_m * r_fore[:, :, 0]
        rot = r_fore @ self.mount
        if a.left_handed:  # mirror image through the x-z plane: still a proper rotation
            pos = pos @ MIRROR_Y
            rot = MIRROR_Y @ rot @ MIRROR_Y
        return pos, rot

    def shoulder_height(self, t: float) -> float:
        a = self.athlete
        return float(self.ch["hip_z"](np.array([t]))[0] + a.trunk_len_m)


def velocity(body: Body, t: np.ndarray) -> np.ndarray:
    """Sensor velocity (n, 3), m/s, earth frame."""
    t = np.asarray(t, dtype=float).ravel()
    pos, _ = body.pose(np.concatenate([t - FD_STEP_S, t + FD_STEP_S]))
    return (pos[len(t):] - pos[:len(t)]) / (2 * FD_STEP_S)


@dataclass
class TrueSignals:
    time_s: np.ndarray
    position_m: np.ndarray  # (n, 3) earth
    velocity_mps: np.ndarray  # (n, 3) earth
    accel_mps2: np.ndarray  # (n, 3) earth, kinematic
    rotation: np.ndarray  # (n, 3, 3) sensor -> earth
    specific_force_g: np.ndarray  # (n, 3) sensor frame
    gyro_dps: np.ndarray  # (n, 3) sensor frame

    @property
    def speed_mps(self) -> np.ndarray:
        return np.linalg.norm(self.velocity_mps, axis=1)


def true_signals(body: Body, t: np.ndarray, chunk: int = 20000) -> TrueSignals:
    """The ideal sensor's readings at times t (evaluated in chunks to bound memory)."""
    t = np.asarray(t, dtype=float).ravel()
    parts = []
    for i in range(0, len(t), chunk):
        tt = t[i:i + chunk]
        n = len(tt)
        pos, rot = body.pose(np.concatenate([tt - FD_STEP_S, tt, tt + FD_STEP_S]))
        p_m, p_0, p_p = pos[:n], pos[n:2 * n], pos[2 * n:]
        r_m, r_0, r_p = rot[:n], rot[n:2 * n], rot[2 * n:]
        vel = (p_p - p_m) / (2 * FD_STEP_S)
        acc = (p_p - 2 * p_0 + p_m) / FD_STEP_S**2
        acc_minus_g = acc + np.array([0.0, 0.0, GRAVITY_MPS2])
        f_g = np.einsum("nji,nj->ni", r_0, acc_minus_g) / GRAVITY_MPS2
        w_skew = np.einsum("nji,njk->nik", r_0, (r_p - r_m) / (2 * FD_STEP_S))
        w = 0.5 * np.stack([w_skew[:, 2, 1] - w_skew[:, 1, 2], w_skew[:, 0, 2] - w_skew[:, 2, 0],
                            w_skew[:, 1, 0] - w_skew[:, 0, 1]], -1)
        parts.append((p_0, vel, acc, r_0, f_g, np.degrees(w)))
    cat = [np.concatenate([p[k] for p in parts]) for k in range(6)] if parts else \
        [np.zeros((0, 3))] * 3 + [np.zeros((0, 3, 3))] + [np.zeros((0, 3))] * 2
    return TrueSignals(t, *cat)

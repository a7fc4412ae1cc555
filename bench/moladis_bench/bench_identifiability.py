"""How far apart can two throws be that a +-16 g recording cannot tell apart?

    moladis bench identifiability   (writes bench/identifiability.md; --quick: 4 speeds)

For each clipped +-16 g bench throw we look for a second, equally physical throw that gives the
same recording sample for sample. Change the true specific force only where an axis is saturated,
by an amount delta(t) that
  - keeps every saturated reading saturated (the axis still reads at least the clip level, or
    the truth where sensor noise clipped a truth just below it),
  - adds no velocity over the whole capture (the world-frame integral of R delta is zero, so the
    closing still, and everything after the clipped stretch, is unchanged); in the stricter
    variant it adds no net displacement either (the twin ends where the throw ends),
  - is smooth (cubic B-splines with 25 ms knots, the shortest feature of the true excess), and
  - keeps every axis within a physical bound, |f_axis| <= |w|^2 r + |dw/dt| r + 2 g with
    r = 1.6 m (the largest hand radius of the physics brief; w the sensor's true body rate),
  - keeps the hand no faster than its reach swept at the sensor's rate, |v| <= |w| r + 3 m/s,
  - and is no more extreme than the true throw itself: no axis above the throw's largest load
    |f|, and no axis changing faster than the throw's fastest-changing axis does anywhere.
The gyroscope, the unsaturated axes and the clip levels are untouched, so any reconstruction
returns the same number for both throws, whatever it does. The largest and smallest peak speed
among such throws (two linear programs: the most speed added at the true release along the true
release direction, and the least largest speed along the true direction over the stretch; the
reported ends are those twins' real peaks, so the range is one that real twins span, an inner
bound of the true one) bound what any method can promise: its worst-case error on that
recording is at least half the range.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import generator_bench as bench
from moladis.kinematics import quaternion as quat
from moladis.kinematics.clip_smooth import cubic_bspline, trapezoid_weights
from moladis.kinematics.clipping import detect_clipping
from moladis.kinematics.sensors import split_sensor
from moladis.kinematics.types import STANDARD_GRAVITY_MPS2

KNOT_S = 0.025
REACH_M = 1.6
TRUNK_MPS = 3.0  # the trunk's own speed across the circle, at most
SLACK_G = 2.0  # gravity and the trunk's own acceleration on top of the rotation terms


@dataclass
class Range:
    true_peak_mps: float
    low_mps: float
    high_mps: float
    clipped_axes: int
    truth_within_bound: bool
    delta_high: list = field(default_factory=list)  # (axis, rows, m/s^2 added) of the fastest twin

    @property
    def half_width_pct(self) -> float:
        return 50.0 * (self.high_mps - self.low_mps) / self.true_peak_mps


def _bspline(time_s: np.ndarray, t0: float, t1: float) -> np.ndarray:
    count = max(4, int(round((t1 - t0) / KNOT_S)) + 3)
    step = (t1 - t0) / (count - 1)
    return cubic_bspline((time_s[:, None] - (t0 + step * np.arange(count))[None, :]) / step)


def _local_frames(v: np.ndarray) -> np.ndarray:
    """(n, 3, 3): rows are the velocity's direction and two directions across it."""
    u = v / np.maximum(np.linalg.norm(v, axis=1, keepdims=True), 1e-9)
    helper = np.where(np.abs(u[:, 2:3]) < 0.9, [[0.0, 0.0, 1.0]], [[1.0, 0.0, 0.0]])
    p1 = np.cross(u, helper)
    p1 /= np.linalg.norm(p1, axis=1, keepdims=True)
    return np.stack([u, p1, np.cross(u, p1)], axis=1)


def _axis_runs(column: np.ndarray) -> list[tuple[int, int]]:
    edges = np.diff(np.concatenate(([0], column.astype(np.int8), [0])))
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1))


def ideal_and_recorded(generator: str, seed: int, sensor: str, speed_mps: float):
    """(ideal capture, recorded capture, truth) of one bench throw."""
    make = bench.available_generators()[generator]
    ideal, _ = bench.throw_capture(generator, make, seed, sensor, speed_mps, ideal=True)
    recorded, truth = bench.throw_capture(generator, make, seed, sensor, speed_mps)
    return ideal, recorded, truth


def peak_range(generator: str, seed: int, sensor: str, speed_mps: float, *,
               same_end_position: bool = False) -> Range | None:
    """`same_end_position`: only twins that also end where the throw ends (no net displacement)."""
    ideal, recorded, truth = ideal_and_recorded(generator, seed, sensor, speed_mps)
    clip = detect_clipping(recorded.accel_g, split_sensor(sensor)[0].accel_range_g)
    if not clip.mask.any():
        return None
    t = truth.time_s
    rot = quat.to_matrix(truth.quaternion_wxyz)
    force = STANDARD_GRAVITY_MPS2 * ideal.accel_g  # true specific force, sensor frame, m/s^2
    rate = np.radians(ideal.gyro_dps)
    bound = (np.linalg.norm(rate, axis=1) ** 2 + np.linalg.norm(np.gradient(rate, t, axis=0), axis=1)) * REACH_M
    bound += SLACK_G * STANDARD_GRAVITY_MPS2
    # No more extreme than the true throw itself: its largest load and its fastest-changing axis.
    bound = np.minimum(bound, np.linalg.norm(force, axis=1).max())
    jerk_max = float(np.abs(np.diff(force, axis=0) / np.diff(t)[:, None]).max())
    w = trapezoid_weights(t, 0, len(t) - 1)
    k_peak = truth.peak_index
    u = truth.velocity_mps[k_peak] / np.linalg.norm(truth.velocity_mps[k_peak])
    blocks = []  # (axis, rows, sign, basis)
    for axis in range(3):
        for a, b in _axis_runs(clip.mask[:, axis]):
            rows = np.arange(a, b + 1)
            basis = _bspline(t[rows], t[max(a - 1, 0)], t[min(b + 1, len(t) - 1)])
            blocks.append((axis, rows, np.sign(recorded.accel_g[rows, axis]), basis))
    n_var = sum(bl[3].shape[1] for bl in blocks)
    a_ub, b_ub, a_eq = [], [], np.zeros((3, n_var))
    objective = np.zeros(n_var)
    velocity_change = []  # per block: (rows, (len(rows), 3, m)) world velocity added at each row
    col = 0
    within = True
    for axis, rows, sign, basis in blocks:
        m = basis.shape[1]
        level = STANDARD_GRAVITY_MPS2 * np.abs(clip.level_g[axis, (sign > 0).astype(int)])
        signed = sign * force[rows, axis]
        within &= bool(np.all(signed <= bound[rows] + 1e-9))
        block = np.zeros((len(rows), n_var))
        block[:, col:col + m] = basis  # the excess (sign * delta) at each row
        a_ub.append(-block)  # sign * (f + delta) >= level
        b_ub.append(np.maximum(signed - level, 0.0))  # noise can clip a truth just below the level
        a_ub.append(block)  # sign * (f + delta) <= bound
        b_ub.append(np.maximum(bound[rows] - signed, 0.0))
        step = np.diff(t[rows])[:, None]
        slope = (block[1:] - block[:-1]) / step  # sign * d(delta)/dt between rows
        true_slope = np.diff(signed) / step[:, 0]
        a_ub.extend([slope, -slope])  # |d(f + delta)/dt| <= the throw's own largest
        b_ub.extend([np.maximum(jerk_max - true_slope, 0.0), np.maximum(jerk_max + true_slope, 0.0)])
        impulse = (w[rows] * sign)[:, None, None] * rot[rows][:, :, axis][:, :, None] * basis[:, None, :]
        a_eq[:, col:col + m] = impulse.sum(axis=0)
        objective[col:col + m] = np.einsum("i,kim->m", u, impulse[rows <= k_peak])
        velocity_change.append((rows, col, impulse))
        col += m
    # The hand is never faster than its reach swept at the sensor's rate plus the trunk's own
    # speed: |v| <= |w| r + 3 m/s, as a box in the frame of the true velocity (it holds the ball).
    first = min(bl[1][0] for bl in blocks)
    last = max(bl[1][-1] for bl in blocks)
    span = np.arange(first, last + 1)
    cumulative = np.zeros((len(span), 3, n_var))
    for rows, c0, impulse in velocity_change:
        m = impulse.shape[2]
        step = np.zeros((len(span), 3, m))
        step[rows - first] = impulse
        cumulative[:, :, c0:c0 + m] = np.cumsum(step, axis=0)
    limit = np.linalg.norm(rate[span], axis=1) * REACH_M + TRUNK_MPS
    v_true = truth.velocity_mps[span]
    frames = _local_frames(v_true)  # (len, 3 directions, 3)
    proj = np.einsum("kdi,kiv->kdv", frames, cumulative).reshape(-1, n_var)
    v_proj = np.einsum("kdi,ki->kd", frames, v_true).reshape(-1)
    lim = np.repeat(limit, 3)
    within &= bool(np.all(np.abs(v_proj) <= lim + 1e-9))
    a_ub.extend([proj, -proj])
    b_ub.extend([np.maximum(lim - v_proj, 0.0), np.maximum(lim + v_proj, 0.0)])
    a_ub, b_ub = np.vstack(a_ub), np.concatenate(b_ub)
    # Optionally it also ends where the throw ends: no net displacement (velocity is back to the
    # truth's after the stretch, so only the span counts). Nothing measures the end position, so
    # this is a stricter twin than the recording needs; the table reports both.
    if same_end_position:
        a_eq = np.vstack([a_eq, np.einsum("k,kiv->iv", np.gradient(t[span]), cumulative)])
    from scipy.optimize import linprog  # HiGHS; only this benchmark needs scipy

    def twin_peak(x: np.ndarray) -> float:
        dv = np.zeros((len(t), 3))
        for rows, c0, impulse in velocity_change:
            dv[rows] += impulse @ x[c0:c0 + impulse.shape[2]]
        return float(np.linalg.norm(truth.velocity_mps + np.cumsum(dv, axis=0), axis=1).max())

    b_eq = np.zeros(len(a_eq))
    # Fastest twin: the most speed added at the true release, along the true release direction.
    res = linprog(-objective, A_ub=a_ub, b_ub=b_ub, A_eq=a_eq, b_eq=b_eq, bounds=(None, None), method="highs")
    if res.status != 0:
        return None
    peaks = [twin_peak(res.x), truth.peak_speed_mps]  # the throw itself is a twin too (delta = 0)
    highest = [(axis, rows, sign * (basis @ res.x[c0:c0 + basis.shape[1]]))
               for (axis, rows, sign, basis), (_, c0, _) in zip(blocks, velocity_change)]
    # Slowest twin: the least speed along the true direction at its fastest sample of the span
    # (min s with u_k . v_k <= s; outside the span the speed is the truth's).
    outside = np.ones(len(t), dtype=bool)
    outside[span] = False
    floor = float(np.linalg.norm(truth.velocity_mps[outside], axis=1).max()) if outside.any() else 0.0
    along = np.einsum("ki,kiv->kv", frames[:, 0], cumulative)
    a_min = np.hstack([np.vstack([a_ub, along]),
                       np.concatenate([np.zeros(len(a_ub)), -np.ones(len(span))])[:, None]])
    b_min = np.concatenate([b_ub, -np.einsum("ki,ki->k", frames[:, 0], v_true)])
    cost = np.zeros(n_var + 1)
    cost[-1] = 1.0
    res = linprog(cost, A_ub=a_min, b_ub=b_min, A_eq=np.hstack([a_eq, np.zeros((len(a_eq), 1))]), b_eq=b_eq,
                  bounds=[(None, None)] * n_var + [(floor, None)], method="highs")
    if res.status == 0:
        peaks.append(twin_peak(res.x[:n_var]))
    return Range(truth.peak_speed_mps, min(peaks), max(peaks), int(clip.mask.any(axis=0).sum()), within,
                 highest)


def _pipeline_error_pct(generator: str, seed: int, sensor: str, speed_mps: float) -> float:
    """moladis process's peak-speed error on the recording (the same for the throw's twins)."""
    from moladis.kinematics.pipeline import process_moladis

    _, recorded, truth = ideal_and_recorded(generator, seed, sensor, speed_mps)
    result = process_moladis(recorded, accel_range_g=split_sensor(sensor)[0].accel_range_g)
    return 100.0 * (result.peak_speed_mps / truth.peak_speed_mps - 1.0)


def main(out: str | None = None, quick: bool = False) -> int:
    from pathlib import Path

    speeds = np.linspace(12.0, 26.0, 4 if quick else 24)
    lines = [
        "# Identifiability of the peak speed on a +-16 g recording",
        "",
        "Written by `moladis bench identifiability` (bench/moladis_bench/bench_identifiability.py,",
        "whose docstring states the constraints). For every clipped +-16 g bench throw: the lowest and",
        "highest peak speed of a second throw that gives the same recording sample for sample, within",
        "the stated physical bounds. No reconstruction can tell the two apart, so its worst-case",
        "error on that recording is at least half the range (\"half-range\").",
        "",
        f"{len(speeds)} release speeds 12-26 m/s x {len(bench.SIXTEEN_G)} IMUs per generator. The last column",
        "is the pipeline's error on the same recordings: where it is far below the half-range, its",
        "prior (the shape it assumes for the missing excess) happens to match that generator's throws,",
        "and a generator whose throws are the twins would see the half-range as its error.",
        "",
        "| generator | clipped throws | twins: half-range median / p90 / max % | > 8 % | > 5 % "
        "| twins ending where the throw ends: median / p90 / max % | > 8 % | > 5 % | truth within the bounds "
        "| the pipeline's own \\|error\\| median / p90 / max % |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    by_axes: dict[int, list[tuple[float, float]]] = {}

    def cells(half: np.ndarray) -> str:
        return (f"{np.median(half):.2f} / {np.percentile(half, 90):.2f} / {half.max():.2f} | "
                f"{np.mean(half > 8):.0%} | {np.mean(half > 5):.0%}")

    for generator in bench.available_generators():
        ranges, errors = [], []
        for seed, speed in enumerate(speeds):
            for sensor in bench.SIXTEEN_G:
                r = peak_range(generator, seed, sensor, float(speed))
                if r is not None:
                    errors.append(abs(_pipeline_error_pct(generator, seed, sensor, float(speed))))
                    strict = peak_range(generator, seed, sensor, float(speed), same_end_position=True)
                    if strict is None:  # the solver gave up (the throw itself is always a twin)
                        raise RuntimeError(f"no strict twin range for {generator} seed {seed} {sensor}")
                    ranges.append((r, strict))
                    by_axes.setdefault(r.clipped_axes, []).append((r.half_width_pct, strict.half_width_pct))
        loose = np.array([r.half_width_pct for r, _ in ranges])
        strict = np.array([s.half_width_pct for _, s in ranges])
        lines.append(f"| {generator} | {len(ranges)} | {cells(loose)} | {cells(strict)} | "
                     f"{np.mean([r.truth_within_bound for r, _ in ranges]):.0%} | "
                     f"{np.median(errors):.2f} / {np.percentile(errors, 90):.2f} / {max(errors):.2f} |")
        print(lines[-1], flush=True)
    lines += ["", "By the number of axes that clip (every generator):", "",
              "| clipped axes | throws | twins: half-range median / p90 / max % | > 8 % | > 5 % "
              "| ending where the throw ends | > 8 % | > 5 % |", "|---|---|---|---|---|---|---|---|"]
    for axes in sorted(by_axes):
        h = np.array(by_axes[axes])
        lines.append(f"| {axes} | {len(h)} | {cells(h[:, 0])} | {cells(h[:, 1])} |")
    target = Path(out) if out else Path(__file__).resolve().parents[2] / "bench" / "identifiability.md"
    target.write_text("\n".join(lines) + "\n")
    print(f"wrote {target}")
    return 0

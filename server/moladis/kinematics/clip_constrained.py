"""Clipped-stretch reconstruction under the two-sided velocity constraint (moladis-1.6).

Velocity integrated forward from the opening still is good up to the clip start; integrated
backward from the closing still (the athlete ends at rest) it is good back to the clip end. So
the earth-frame integral of the reconstructed specific force over the stretch must equal the
difference of the two: three linear equations every admissible reconstruction meets, on any
throw, whatever the motion's structure. Each lever-arm candidate is fitted by least squares on
the unclipped samples next to the stretch *subject to* those equations (a KKT system), so the
fit supplies only the shape over the stretch (from the gyroscope) and the constraint supplies
the size. The candidates that meet the constraint and predict held-out samples become the
interval's alternatives: their spread is what the data could not pin down.
"""

from __future__ import annotations

import numpy as np

from dataclasses import dataclass, field

from .clipping import (
    ACCEPT_FLOOR_G,
    ACCEPT_RATIO,
    CANDIDATES,
    DRIFT_RIDGE,
    FIT_WINDOWS_S,
    HELDOUT_BAND_FRACTION,
    HELDOUT_BAND_S,
    ClipReport,
    _columns,
    _skew,
    angular_acceleration,
    merged_stretches,
    velocity_left_at_closing_still,
)
from .reconstruction import Capture, Reconstruction, StretchFit
from .solver import ScaledSpd, identity, solve_scaled_spd
from . import fit_kernels
from .types import STANDARD_GRAVITY_MPS2

# The constraint is as good as the closing still's drift (0.3 m/s median on unclipped
# simulator throws, moladis-1.5): the interval also shifts it by this much per axis.
CONSTRAINT_DRIFT_MPS = 0.3
CONSTRAINT_SIGMA_MPS = 0.3
FIT_SIGMA_G = 0.02  # floor of the model error on unclipped samples (sensor noise)
CORRELATED_ROWS = 320  # chosen on the simulator (5, 20, 80, 320, 2000 tried: 320 best median and max)
RIDGE = 1e-9  # solver.py's conditioning ridge
# The fit's batches run in fit_kernels (compiled); False runs the numpy reference instead
# (tests/kinematics/test_fit_kernels.py compares the two).
COMPILED = True


@dataclass(frozen=True)
class ConstrainedSettings:
    candidates: dict = field(default_factory=lambda: dict(CANDIDATES))  # every one is fitted ...
    # ... but the number is written only from the simple ones: with the size pinned by the
    # constraint, the drifting models' extra freedom only bends the shape (on the simulator they
    # do not help); they stay as alternatives, so where the arm really drifts the interval says so.
    chosen_from: tuple = ("arm+offset", "arm+pivot", "arm+offset+pivot")
    fit_windows_s: tuple = FIT_WINDOWS_S
    heldout_band_fraction: float = HELDOUT_BAND_FRACTION
    heldout_band_s: tuple = HELDOUT_BAND_S
    accept_ratio: float = ACCEPT_RATIO
    accept_floor_g: float = ACCEPT_FLOOR_G
    drift_ridge: float = DRIFT_RIDGE
    residual_z: float = 1.0  # the held-out residual, as a timing alternative
    clamp_iterations: int = 3  # active set for "never below the clip level"
    constraint_drift_mps: float = CONSTRAINT_DRIFT_MPS
    constraint_sigma_mps: float = CONSTRAINT_SIGMA_MPS
    fit_sigma_g: float = FIT_SIGMA_G
    correlated_rows: int = CORRELATED_ROWS
    ridge: float = RIDGE


DEFAULT_SETTINGS = ConstrainedSettings()


def fit_normal_equations(a, y, n_fixed, cfg: ConstrainedSettings = DEFAULT_SETTINGS):
    """(A'A + drift ridge, A'y) over the rows, each row weighted by the model's own error
    there: 1 / (sigma^2 CORRELATED_ROWS), sigma = the plain (unconstrained) fit's RMS residual,
    at least FIT_SIGMA_G. Accumulated once per candidate and row set (the firmware's pass)."""
    p = a.shape[1]
    normal = a.T @ a
    if n_fixed < p:
        normal[n_fixed:, n_fixed:] += cfg.drift_ridge * len(y) * np.eye(p - n_fixed)
    rhs = a.T @ y
    x0 = solve_scaled_spd(normal, rhs, cfg.ridge)
    sigma_g = max(float(np.sqrt(np.mean((a @ x0 - y) ** 2))), cfg.fit_sigma_g)
    w = 1.0 / (sigma_g**2 * cfg.correlated_rows)
    return normal * w, rhs * w


def solve_constrained(normal_w, rhs_w, c, d, cfg: ConstrainedSettings = DEFAULT_SETTINGS):
    """min |a x - y|^2 / (sigma^2 CORRELATED_ROWS) + |c x - d|^2 / CONSTRAINT_SIGMA_MPS^2.

    Soft, not hard: where the clipped axes can barely change the velocity (a direction the
    excess cannot reach), a hard constraint would demand a huge arm; a weighted one leaves the
    closing still's drift where it is."""
    sigma2 = cfg.constraint_sigma_mps**2
    return solve_scaled_spd(normal_w + c.T @ c / sigma2, rhs_w + c.T @ d / sigma2, cfg.ridge)


class _Stretch:
    """Design matrices of one stretch, shared by every candidate and window."""

    def __init__(self, accel_g, mask, time_s, gyro_rps, alpha, rot, s, e, level_g, cfg: ConstrainedSettings):
        t = time_s
        self.s, self.e = s, e
        self.cfg = cfg
        duration = float(t[e] - t[s])
        self.band = float(np.clip(cfg.heldout_band_fraction * duration, *cfg.heldout_band_s))
        outer = self.band + max(cfg.fit_windows_s)
        self.lo = lo = int(np.searchsorted(t, t[s] - outer))
        self.hi = hi = int(np.searchsorted(t, t[e] + outer, side="right"))
        tt = t[lo:hi]
        sw = _skew(gyro_rps[lo:hi])
        lever = (sw @ sw + _skew(alpha[lo:hi])) / STANDARD_GRAVITY_MPS2
        self.rt = rt = np.transpose(rot[lo:hi], (0, 2, 1))
        eye = np.broadcast_to(np.eye(3), lever.shape)
        tau = ((tt - 0.5 * (t[s] + t[e])) / (0.5 * duration + outer))[:, None, None]
        self.target = accel_g[lo:hi] - rt[:, :, 2]
        self.ok = ~mask[lo:hi]
        self.before = tt < 0.5 * (t[s] + t[e])
        self.gap = np.maximum(np.maximum(t[s] - tt, tt - t[e]), 0.0)
        self.designs = {name: np.concatenate([_columns(k, lever, rt, eye, tau) for k in kinds], axis=2)
                        for name, (kinds, _) in cfg.candidates.items()}
        # Trapezoid weights of the stretch's samples (its neighbours are unclipped, unchanged).
        k = np.arange(s, e + 1)
        self.w = 0.5 * (t[np.minimum(k + 1, len(t) - 1)] - t[np.maximum(k - 1, 0)])
        self.rot = rot[s:e + 1]
        self.raw = accel_g[s:e + 1]
        self.clip = mask[s:e + 1]
        self._normal = {}  # (candidate, row set) -> weighted normal equations
        self._first = {}  # candidate -> the constraint with every clipped entry active (each fit's first round)
        self._heldout = {}  # candidate -> (design rows, target) of the held-out samples
        self._entries = {}  # candidate -> each clipped entry's share of the constraint (see `constraint`)
        self._padded = None  # (candidates, m, 3, widest p): stretch_designs for fit_kernels
        inside = slice(s - lo, e - lo + 1)
        self.stretch_designs = {name: d[inside] for name, d in self.designs.items()}
        self.gravity_body = rt[inside, :, 2]
        self.weighted_rot = STANDARD_GRAVITY_MPS2 * self.w[:, None, None] * self.rot
        self.sign = np.sign(self.raw)
        self.floor = np.where(self.sign > 0, level_g[:, 1][None, :], level_g[:, 0][None, :])

    def constraint(self, name, active):
        """(J, j0): earth velocity change (m/s) from replacing the `active` clipped entries by
        the model, = J x + j0: the sum over active entries (sample n, axis j) of
        W[n, :, j] (D[n, j, :] x + gravity[n, j] - raw[n, j]), W the weighted rotation. Each entry's
        share is formed once per candidate, so an active set costs one matrix-vector product."""
        if name not in self._entries:
            d = self.stretch_designs[name]  # (m, 3, p)
            m, _, p = d.shape
            w_by_axis = self.weighted_rot.transpose(0, 2, 1)  # (m, j, i)
            per_x = (w_by_axis[:, :, :, None] * d[:, :, None, :]).reshape(3 * m, 3 * p)
            per_one = (w_by_axis * (self.gravity_body - self.raw)[:, :, None]).reshape(3 * m, 3)
            self._entries[name] = (np.concatenate([per_x, per_one], axis=1), p)
        entries, p = self._entries[name]
        both = active.reshape(-1).astype(float) @ entries
        return both[:3 * p].reshape(3, p), both[3 * p:]

    def model_many(self, name, x):
        """Model accelerometer (g) on the stretch's samples for each solution of a stack (b, p): (b, m, 3)."""
        d = self.stretch_designs[name]
        return (x @ d.reshape(-1, d.shape[2]).T).reshape(len(x), -1, 3) + self.gravity_body

    def constraint_many(self, name, active):
        """`constraint` of each active set of a stack (b, m, 3): (J (b, 3, p), j0 (b, 3))."""
        self.constraint(name, self.clip)  # forms the entries
        entries, p = self._entries[name]
        both = active.reshape(len(active), -1).astype(float) @ entries
        return both[:, :3 * p].reshape(-1, 3, p), both[:, 3 * p:]

    def normal_equations(self, name, jobs):
        """`fit_normal_equations` of each (key, rows) of `jobs` not formed yet (None: too few rows
        or a singular plain fit): compiled (fit_kernels), or the numpy reference below, which
        also redoes a batch with a singular plain fit (LAPACK decides which)."""
        kinds, p = self.cfg.candidates[name]
        n_fixed = 3 * sum(1 for k in kinds if not k.startswith("t"))
        todo = {}
        for key, rows in jobs:
            if (name, key) not in self._normal and key not in todo:
                if np.count_nonzero(rows) < 4 * p:
                    self._normal[name, key] = None
                else:
                    todo[key] = rows
        if not todo:
            return
        if COMPILED and len(todo) <= 8:  # the kernel sums 2^len(todo) groups of rows
            normal, rhs, status = fit_kernels.normal_equations(
                self.designs[name], self.target, np.stack(list(todo.values())), n_fixed, self.cfg.drift_ridge,
                self.cfg.ridge, self.cfg.fit_sigma_g, float(self.cfg.correlated_rows))
            if (status == 1).all():
                for key, nm, r in zip(todo, normal, rhs):
                    self._normal[name, key] = (nm, r)
                return
        self._normal_equations_reference(
            name, {key: (self.designs[name][rows], self.target[rows]) for key, rows in todo.items()}, n_fixed)

    def _normal_equations_reference(self, name, todo, n_fixed):
        """numpy: `todo` maps each key to its (design rows, target); the plain fits of one
        candidate are solved as one stack."""
        p = self.cfg.candidates[name][1]
        normal = np.stack([a.T @ a for a, _ in todo.values()])
        if n_fixed < p:
            count = np.array([len(y) for _, y in todo.values()], dtype=float)
            normal[:, n_fixed:, n_fixed:] += (self.cfg.drift_ridge * count)[:, None, None] * identity(p - n_fixed)
        rhs = np.stack([a.T @ y for a, y in todo.values()])
        try:
            plain = ScaledSpd(normal, self.cfg.ridge).solve(rhs)
        except np.linalg.LinAlgError:  # some plain fit is singular: find which, one by one
            for key, (a, y) in todo.items():
                try:
                    self._normal[name, key] = fit_normal_equations(a, y, n_fixed, self.cfg)
                except np.linalg.LinAlgError:
                    self._normal[name, key] = None
            return
        for (key, (a, y)), nm, r, x0 in zip(todo.items(), normal, rhs, plain):
            sigma_g = max(float(np.sqrt(np.mean((a @ x0 - y) ** 2))), self.cfg.fit_sigma_g)
            w = 1.0 / (sigma_g**2 * self.cfg.correlated_rows)
            self._normal[name, key] = (nm * w, r * w)

    def fit_many(self, name, jobs, left):
        """`fit_batch` of one candidate: jobs of (key, rows, shift)."""
        return self.fit_batch([(name, key, rows, shift) for key, rows, shift in jobs], left)

    def fit_batch(self, jobs, left):
        """Constrained fits, one per (candidate, key, rows, shift) of `jobs`: on `rows` (bool
        lo..hi x 3, named by `key`, so its normal equations are formed once), with the
        closing-still velocity `left` moved by `shift`; the stretch's clipped entries written with
        the model, never below the clip level (an active set). A list of (x, stretch rows) or None,
        in the order of `jobs`.

        The systems of every candidate are solved together, one stack per round: each candidate's
        unknowns padded to the widest one's with an identity block (decoupled, so its solution
        there is 0). The model and the constraint stay one product per candidate, unpadded
        (padded, the products grow with the widest candidate and cost more than they save)."""
        for name in dict.fromkeys(job[0] for job in jobs):
            self.normal_equations(name, [(key, rows) for n, key, rows, _ in jobs if n == name])
        out = [None] * len(jobs)
        live = [i for i, (name, key, _, _) in enumerate(jobs) if self._normal[name, key] is not None]
        if not live:
            return out
        if COMPILED and self._fit_compiled(jobs, live, left, out):
            return out
        return self._fit_batch_reference(jobs, live, left, out)

    def _fit_compiled(self, jobs, live, left, out):
        """fit_kernels.active_set_fits on the `live` jobs, written into `out`; False (and `out`
        untouched) when some system is singular: the reference then decides which fits fail."""
        if self._padded is None:
            names = list(self.cfg.candidates)
            width = max(p for _, p in self.cfg.candidates.values())
            m = self.e - self.s + 1
            self._padded = padded = np.zeros((len(names), m, 3, width))
            for c, name in enumerate(names):
                padded[c, :, :, :self.cfg.candidates[name][1]] = self.stretch_designs[name]
            self._index = {name: c for c, name in enumerate(names)}
            self._sizes = np.array([self.cfg.candidates[name][1] for name in names], dtype=np.int64)
            # C-contiguous, so every call has the types warm_up compiled.
            self._stretch_arrays = tuple(np.ascontiguousarray(a, dtype=a.dtype) for a in (
                self.gravity_body, self.weighted_rot, self.raw, self.clip, self.sign, self.floor))
        width = self._padded.shape[3]
        normal_w = np.zeros((len(live), width, width))
        rhs_w = np.zeros((len(live), width))
        which = np.empty(len(live), dtype=np.int64)
        for j, i in enumerate(live):
            name, key = jobs[i][0], jobs[i][1]
            nm, r = self._normal[name, key]
            p = len(r)
            normal_w[j, :p, :p] = nm
            rhs_w[j, :p] = r
            which[j] = self._index[name]
        shift = np.array([jobs[i][3] for i in live], dtype=float).reshape(len(live), 3)
        x, rows, solved, singular = fit_kernels.active_set_fits(
            normal_w, rhs_w, which, self._sizes, shift, np.ascontiguousarray(left, dtype=float), self._padded,
            *self._stretch_arrays, self.cfg.constraint_sigma_mps**2, self.cfg.ridge, self.cfg.clamp_iterations)
        if singular:
            return False
        for j, i in enumerate(live):
            if solved[j]:
                out[i] = (x[j, :self._sizes[which[j]]], rows[j])
        return True

    def _fit_batch_reference(self, jobs, live, left, out):
        """numpy: the reference of _fit_compiled, and where a system is singular."""
        names = list(dict.fromkeys(jobs[i][0] for i in live))
        sizes = [self.cfg.candidates[name][1] for name in names]
        width = max(sizes)
        which = np.array([names.index(jobs[i][0]) for i in live])  # each fit's candidate
        normal_w = np.tile(identity(width), (len(live), 1, 1))
        rhs_w = np.zeros((len(live), width))
        jac = np.zeros((len(live), 3, width))
        j0 = np.zeros((len(live), 3))
        for c, (name, p) in enumerate(zip(names, sizes)):
            of = np.flatnonzero(which == c)
            normal_w[of, :p, :p] = np.stack([self._normal[name, jobs[live[j]][1]][0] for j in of])
            rhs_w[of, :p] = np.stack([self._normal[name, jobs[live[j]][1]][1] for j in of])
            # Every fit starts with all clipped entries active: that round's constraint depends on
            # the candidate only.
            if name not in self._first:
                self._first[name] = self.constraint(name, self.clip)
            jac[of, :, :p], j0[of] = self._first[name]
        shift = np.stack([jobs[i][3] for i in live])
        sigma2 = self.cfg.constraint_sigma_mps**2
        clip, sign, floor = self.clip, self.sign, self.floor
        active = np.broadcast_to(clip, (len(live),) + clip.shape)
        ids = np.array(live)
        model = np.empty((len(live),) + clip.shape)
        for round_ in range(self.cfg.clamp_iterations):
            d = -(left + j0) + shift
            jac_t = jac.transpose(0, 2, 1)
            system = ScaledSpd(normal_w + jac_t @ jac / sigma2, self.cfg.ridge)
            rhs = rhs_w + (jac_t @ d[:, :, None])[:, :, 0] / sigma2
            try:
                x = system.solve(rhs)
                solved = np.ones(len(ids), dtype=bool)
            except np.linalg.LinAlgError:  # which one is singular: that fit fails, as alone
                x = np.zeros(rhs.shape)
                solved = np.zeros(len(ids), dtype=bool)
                for j in range(len(ids)):
                    try:
                        x[j] = solve_constrained(normal_w[j], rhs_w[j], jac[j], d[j], self.cfg)
                        solved[j] = True
                    except np.linalg.LinAlgError:
                        pass
            groups = [(c, np.flatnonzero(which == c)) for c in range(len(names))]
            for c, of in groups:
                if len(of):
                    model[of] = self.model_many(names[c], x[of, :sizes[c]])
            below = clip & (sign * model < floor)
            moved = (below & active).any(axis=(1, 2)) & solved
            last = round_ == self.cfg.clamp_iterations - 1
            done = np.flatnonzero(solved & (~moved | last))
            if len(done):  # every finished fit's stretch rows at once: the model, never below the level
                rows = np.where(clip, sign * np.maximum(sign * model[done], floor), self.raw)
                for j, r in zip(done.tolist(), rows):
                    out[ids[j]] = (x[j, :sizes[which[j]]], r)
            if last or not moved.any():
                break
            keep = np.flatnonzero(moved)
            ids, normal_w, rhs_w, shift, which = ids[keep], normal_w[keep], rhs_w[keep], shift[keep], which[keep]
            active = clip & ~below[keep]
            model = model[keep]
            jac, j0 = np.zeros((len(keep), 3, width)), np.zeros((len(keep), 3))
            for c in range(len(names)):
                of = np.flatnonzero(which == c)
                if len(of):
                    jac[of, :, :sizes[c]], j0[of] = self.constraint_many(names[c], active[of])
        return out

    def score(self, name, x):
        if name not in self._heldout:
            heldout = self.ok & (self.gap <= self.band)[:, None]
            self._heldout[name] = (self.designs[name][heldout], self.target[heldout]) if heldout.any() else None
        if self._heldout[name] is None:
            return float("nan")
        design, target = self._heldout[name]
        if COMPILED:
            return fit_kernels.rms_residual(design, target, np.ascontiguousarray(x))
        r = design @ x - target
        return float(np.sqrt(np.mean(r**2)))


@dataclass(frozen=True)
class ConstrainedFit:
    """Every merged clipped stretch that has a closing still, fitted under the velocity constraint.

    Its `Reconstruction` has one StretchFit per merged stretch, with `model`, `heldout_rms_g`,
    `alternatives` (each meeting the constraint) and `unexplained_mps`; model "none" where there
    is no closing still (or no candidate could be fitted): the policy then hands those stretches
    to moladis-1.5's unconstrained fit (clip_leverarm.LeverArmFit)."""

    settings: ConstrainedSettings = field(default_factory=ConstrainedSettings)
    name: str = "constrained_fit"

    def reconstruct(self, capture: Capture, clip: ClipReport, base: Reconstruction | None = None) -> Reconstruction:
        cfg, name = self.settings, self.name
        accel_raw_g = capture.accel_g if base is None else base.accel_g
        time_s, gyro_rps, rot, still = capture.time_s, capture.gyro_rps, capture.rot, capture.still
        fixed = accel_raw_g.copy()
        merged = merged_stretches(clip.mask, time_s)
        stretches = [StretchFit(start=s, end=e, model="none", heldout_rms_g=float("nan")) for s, e in merged]
        out = Reconstruction(name, fixed, stretches)
        if not merged:
            return out
        alpha = angular_acceleration(time_s, gyro_rps)
        # Stretches sharing a motion run share its closing still: a second pass refits each with
        # the others' reconstruction in place (in the first, later ones are still at the level).
        passes = 2 if len(merged) > 1 else 1
        # A stretch's design matrices and normal equations read only the measured force, so the
        # second pass reuses the first's.
        designs = {}
        for fit in stretches * passes:
            s, e = fit.start, fit.end
            if (s, e) not in designs:
                designs[s, e] = _Stretch(accel_raw_g, clip.mask, time_s, gyro_rps, alpha, rot, s, e, clip.level_g,
                                         cfg)
            st = designs[s, e]
            base = fixed.copy()
            base[s:e + 1] = accel_raw_g[s:e + 1]
            left = velocity_left_at_closing_still(base, rot, time_s, still, (s, e))
            if left is None:
                continue
            results = {}
            trains = {window: st.ok & (~(st.gap <= st.band) & (st.gap <= st.band + window))[:, None]
                      for window in cfg.fit_windows_s}
            finals = {window: st.ok & (st.gap <= window)[:, None] for window in cfg.fit_windows_s}
            no_shift = np.zeros(3)
            # Each candidate's and window's training fit (scored on the held-out band) and final
            # fit, all in one stack.
            per = 2 * len(cfg.fit_windows_s)
            fitted_all = st.fit_batch([(cand, f"{kind} {w}", rows_of[w], no_shift) for cand in cfg.candidates
                                       for kind, rows_of in (("train", trains), ("final", finals))
                                       for w in cfg.fit_windows_s], left)
            for c, cand in enumerate(cfg.candidates):
                fitted = fitted_all[c * per:(c + 1) * per]
                for i, window in enumerate(cfg.fit_windows_s):
                    found, final = fitted[i], fitted[len(cfg.fit_windows_s) + i]
                    if found is None:
                        continue
                    score = st.score(cand, found[0])
                    if final is not None and np.isfinite(score):
                        results[f"{cand} {window:g}s constrained"] = (score, final[1], cand, window)
            if not results:
                continue
            simple = {k: v for k, v in results.items() if v[2] in cfg.chosen_from}
            if not simple:
                continue
            best = min(v[0] for v in simple.values())
            accepted = {k: v for k, v in simple.items() if v[0] <= cfg.accept_ratio * best + cfg.accept_floor_g}
            order = sorted(accepted, key=lambda k: (cfg.candidates[accepted[k][2]][1], accepted[k][0]))
            chosen = order[0]
            fit.model = chosen
            fit.heldout_rms_g = accepted[chosen][0]
            fit.scores = {k: v[0] for k, v in results.items()}
            # Every constrained candidate meets the same velocities: their spread is the shape's doubt.
            fit.alternatives = {k: v[1] for k, v in results.items() if k != chosen}
            cand, window = accepted[chosen][2], accepted[chosen][3]
            rows = st.ok & (st.gap <= window)[:, None]
            shifted = []
            for axis in range(3):
                for sign in (-1.0, 1.0):
                    shift = np.zeros(3)
                    shift[axis] = sign * cfg.constraint_drift_mps
                    shifted.append((f"constraint {'xyz'[axis]}{sign:+.0f}", shift))
            # One side only: a model that describes the motion predicts the stretch the same from
            # either side; where it does not, the two one-sided fits (both meeting the velocities)
            # differ in shape, and so in the peak inside the stretch. Solved in one stack with the
            # shifted constraints (each fit's answer is its own: fit_many solves matrix by matrix).
            sides = (("before", st.before), ("after", ~st.before))
            found_all = st.fit_many(cand, [(f"final {window}", rows, shift) for _, shift in shifted]
                                    + [(f"{label} {window}", rows & side[:, None], no_shift) for label, side in sides],
                                    left)
            for (label, _), found in zip(shifted, found_all[:len(shifted)]):
                if found is not None:
                    fit.alternatives[label] = found[1]
            # The model's held-out error as a bias on the clipped axes, outwards over the first half
            # of the stretch and inwards over the second (and the reverse), refitted so the
            # velocities still hold: the profile's timing, which the constraint does not pin.
            count = np.cumsum(st.clip.sum(axis=1))
            half = (count <= 0.5 * count[-1]).astype(float)[:, None]
            for sign in (-1.0, 1.0):
                bias = sign * cfg.residual_z * fit.heldout_rms_g * (2.0 * half - 1.0)
                moved = accepted[chosen][1] + np.where(st.clip, bias * np.sign(st.raw), 0.0)
                fit.alternatives[f"held-out timing {sign:+.0f}"] = np.where(
                    st.clip, np.sign(st.raw) * np.maximum(np.abs(moved), np.abs(st.raw)), moved)
            for (label, _), found in zip(sides, found_all[len(shifted):]):
                if found is not None:
                    fit.alternatives[f"{label} only"] = found[1]
            fixed[s:e + 1] = accepted[chosen][1]
            # Soft: what the fit still leaves at the closing still widens the interval (interval.py).
            fit.unexplained_mps = float(np.linalg.norm(velocity_left_at_closing_still(fixed, rot, time_s, still, (s, e))))
        used = [f.heldout_rms_g for f in stretches if f.model != "none"]
        out.accel_g = fixed
        out.diagnostics.fit_rms_g = max(used, default=0.0)
        return out

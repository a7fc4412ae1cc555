"""The reconstruction policy: which strategy gives the number, which feed the interval, which
raise the flags. The one place these are decided (issue 22); the strategies only answer.

The number (in this order, the first that applies):
  1. `highg_fusion`: the add-on measured through the clip. Then nothing is left to reconstruct
     (the clip report becomes empty) and no lever-arm strategy runs. Not used when its alignment
     says the mounting moved (flag `highg_misaligned`) or it clipped too.
  2. `smooth_refit` (moladis-1.7) on every motion run with a closing still.
  3. `constrained_fit` (moladis-1.6) on each stretch with a closing still that 2 did not refit
     (in practice: 2 refits every run 1.6 constrained, so 1.6's number shows only where 1.7's
     system had nothing to fit, e.g. a stretch clipped on single samples).
  4. `lever_arm_fit` (moladis-1.5) on the stretches without a closing still.
  5. Nothing: clipped samples stay at the level (every candidate failed to predict).
The interval (own, before the class calibration):
  - the alternatives of 3 and 4 (each stretch's accepted candidates, the constraint moved by the
    closing still's drift, the held-out residual as timing or as a bias), integrated around the
    first number (3/4), plus the sensor noise's random walk;
  - widened to include 2's peak (the two priors' disagreement is doubt);
  - with 1: the fused measurement's noise and two sigma of the add-on's scale error.
  Then `interval_calibration` widens it by class (clipped axes, add-on fused).
The flags:
  - `accel_clipped`: a clipped sample is left to reconstruct (not when 1 measured through it);
  - `clip_fit_poor`: some stretch fell back (5), or the worst held-out residual of 3/4 is above
    POOR_FIT_RMS_G, or the own interval is wider than POOR_WIDTH of the peak;
  - `highg_misaligned`: 1's alignment refused.
`peak_speed_reconstructed`: the strategy that gave the number modelled samples (2, 3 or 4).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from . import highg as highg_addon
from .clip_constrained import ConstrainedFit
from .clip_leverarm import LeverArmFit
from .clip_smooth import SmoothRefit
from .clipping import ClipReport
from .highg import HighgFusion
from .interval import NOISE_Z, noise_half_width_mps, peak_interval
from .reconstruction import Capture, Diagnostics, Reconstruction
from .types import STANDARD_GRAVITY_MPS2

POOR_FIT_RMS_G = 0.6  # held-out residual of the chosen model above this: flag clip_fit_poor
POOR_WIDTH = 0.08  # own peak-speed range wider than 8 % of the speed: flag clip_fit_poor


@dataclass
class Measured:
    """The add-on stage's outcome: the force the orientation and the clip stage see."""

    accel_g: np.ndarray
    clip: ClipReport  # empty when the add-on measured through the clip
    fused: object | None = None  # highg.Fused, when used
    residual_g: float | None = None  # the alignment residual, used or not
    flags: list[str] = field(default_factory=list)


@dataclass
class Decision:
    """What the policy decided after the orientation."""

    accel_g: np.ndarray  # the force the trajectory integrates
    number_from: str  # the strategy that gave the number ("none": nothing was modelled)
    trajectory: tuple  # (velocity, position, speed, (k, peak, peak_t, height, angle))
    own_interval_mps: tuple[float, float]
    reconstructed: bool
    flags: list[str]
    stretches: list  # the lever-arm stretches that fed the interval
    diagnostics: Diagnostics


@dataclass(frozen=True)
class ReconstructionPolicy:
    fusion: HighgFusion = field(default_factory=HighgFusion)
    constrained: ConstrainedFit = field(default_factory=ConstrainedFit)
    unconstrained: LeverArmFit = field(default_factory=LeverArmFit)
    smooth: SmoothRefit = field(default_factory=SmoothRefit)
    poor_fit_rms_g: float = POOR_FIT_RMS_G
    poor_width: float = POOR_WIDTH

    def measure(self, capture: Capture, clip: ClipReport, use_highg: bool = True) -> Measured:
        """Number rule 1, before the orientation."""
        out = Measured(capture.accel_g, clip)
        if not use_highg or capture.highg_g is None:
            return out
        found = self.fusion.reconstruct(capture, clip)
        if found is None:
            return out
        fused = found.diagnostics.fused
        out.residual_g = fused.alignment.residual_g
        if fused.alignment.misaligned:
            out.flags.append("highg_misaligned")
            return out
        out.accel_g, out.fused = found.accel_g, fused
        out.clip = ClipReport(mask=np.zeros(capture.accel_g.shape, dtype=bool), level_g=np.zeros((3, 2)))
        return out

    def lever_arms(self, capture: Capture, clip: ClipReport) -> Reconstruction:
        """Number rules 3 and 4: 1.6 where a closing still constrains, 1.5 on the rest."""
        constrained = self.constrained.reconstruct(capture, clip)
        rest = [f for f in constrained.stretches if f.model == "none"]
        stretches = [f for f in constrained.stretches if f.model != "none"]
        out = Reconstruction(self.constrained.name if stretches else "none", constrained.accel_g, stretches,
                             Diagnostics(fit_rms_g=constrained.diagnostics.fit_rms_g))
        if rest:
            free = self.unconstrained.reconstruct(capture, clip, base=constrained,
                                                  only=[(f.start, f.end) for f in rest])
            out.accel_g = free.accel_g
            out.stretches = sorted(stretches + free.stretches, key=lambda f: f.start)
            d = out.diagnostics
            d.fit_rms_g = max(d.fit_rms_g, free.diagnostics.fit_rms_g)
            d.fell_back = free.diagnostics.fell_back
            d.lever_arm_m = free.diagnostics.lever_arm_m
            if any(f.model != "none" for f in free.stretches) and out.strategy == "none":
                out.strategy = self.unconstrained.name
        return out

    def decide(self, capture: Capture, measured: Measured, trajectory: Callable, *, reconstruct: bool = True,
               period_s: float, still_after: Callable | None = None) -> Decision:
        """Everything after the orientation (`capture.rot` set, `capture.accel_g` the measured
        force). `trajectory(accel_g, still)` -> (velocity, position, speed, release metrics).
        `still_after(accel_g)`: the walks' still mask, taken from the lever arms' force; it then
        holds for the trajectory, the interval and the smooth refit (throws: None)."""
        clip, fused = measured.clip, measured.fused
        accel, t, rot = capture.accel_g, capture.time_s, capture.rot
        first = (self.lever_arms(capture, clip) if reconstruct
                 else Reconstruction("none", accel.copy()))
        if still_after is not None:
            capture = Capture(t, accel, capture.gyro_rps, still_after(first.accel_g), capture.first_still, rot,
                              capture.highg_g, capture.highg_range_g)
        still = capture.still
        flags = []
        clipped_any = clip.mask.any(axis=1)
        if clipped_any.any():
            flags.append("accel_clipped")
        traj = trajectory(first.accel_g, still)
        velocity, _, _, (_, peak, *_rest) = traj
        noise = noise_half_width_mps(accel[capture.first_still], t, still)
        if fused is not None:
            noise = highg_addon.noise_half_width_mps(fused, ~still, period_s, NOISE_Z, STANDARD_GRAVITY_MPS2)
        low, high = peak_interval(peak, first.accel_g, accel, first.stretches, clip.mask, rot, t, still, velocity,
                                  noise)
        accel_number, number_from, diagnostics = first.accel_g, first.strategy, first.diagnostics
        if reconstruct and clipped_any.any():
            refit = self.smooth.reconstruct(capture, clip, base=first)
            if refit.diagnostics.refitted_runs:
                accel_number, number_from = refit.accel_g, self.smooth.name
                diagnostics.refitted_runs = refit.diagnostics.refitted_runs
                traj = trajectory(accel_number, still)
                peak = traj[3][1]
                low, high = min(low, peak), max(high, peak)
        if fused is not None:
            down, up = highg_addon.scale_doubt_mps(fused, peak, rot, t, still, traj[0], self.fusion.settings)
            low, high = low - down, high + up
            number_from = self.fusion.name
        reconstructed = bool(diagnostics.refitted_runs) or (reconstruct and first.modelled)
        if reconstruct and clipped_any.any() and (
                diagnostics.fell_back or diagnostics.fit_rms_g > self.poor_fit_rms_g
                or high - low > self.poor_width * max(peak, 1e-9)):
            flags.append("clip_fit_poor")
        diagnostics.fused = fused
        return Decision(accel_number, number_from, traj, (max(0.0, low), high), reconstructed, flags,
                        first.stretches, diagnostics)


POLICY = ReconstructionPolicy()

"""The one interface of the reconstruction (issue 22): a capture and its clip report in; a
reconstructed force, its alternatives and its diagnostics out.

Every method is a strategy with its own settings (a frozen dataclass next to it):
  - `highg.HighgFusion`            the add-on measured through the clip (issue 14)
  - `clip_constrained.ConstrainedFit`  lever arms under the closing still's velocity (moladis-1.6)
  - `clip_leverarm.LeverArmFit`    lever arms, unconstrained (moladis-1.5)
  - `clip_smooth.SmoothRefit`      the smoothest |w|^2-scaled excess (moladis-1.7)
A strategy reads the `Capture` and the `ClipReport` and writes neither: what it found is its own
`Reconstruction`. Which strategy gives the number, which feed the interval and which raise flags
is decided in one place, `policy.py`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from .clipping import ClipReport


@dataclass(frozen=True)
class Capture:
    """What the strategies read, in the IMU's frame. Nobody writes it."""

    time_s: np.ndarray  # (N,)
    accel_g: np.ndarray  # (N, 3) specific force as measured (clipped samples at the level)
    gyro_rps: np.ndarray  # (N, 3) bias removed
    still: np.ndarray  # (N,) bool, the zero-velocity mask
    first_still: slice  # the opening still (or the first 0.1 s without one)
    rot: np.ndarray | None = None  # (N, 3, 3) body -> earth; None before the orientation exists
    highg_g: np.ndarray | None = None  # (N, 3) the add-on's samples, its own frame
    highg_range_g: float = 200.0

    def oriented(self, rot: np.ndarray, accel_g: np.ndarray | None = None) -> Capture:
        """The same capture with its orientation (and, after the add-on's fusion, its force)."""
        return Capture(self.time_s, self.accel_g if accel_g is None else accel_g, self.gyro_rps, self.still,
                       self.first_still, rot, self.highg_g, self.highg_range_g)


@dataclass
class StretchFit:
    """What a lever-arm strategy decided for one merged clipped stretch."""

    start: int  # first and last clipped sample (indices into the capture)
    end: int
    model: str  # the chosen candidate, or "none" (fell back: clipped samples left at the level)
    heldout_rms_g: float  # the chosen candidate's residual on held-out unclipped samples
    # Every candidate the cross-validation accepted: {name: accelerometer rows start..end}.
    alternatives: dict = field(default_factory=dict)
    scores: dict = field(default_factory=dict)  # {name: held-out RMS g} for every candidate tried
    unexplained_mps: float = 0.0  # velocity (m/s) the fit still leaves at the closing still


@dataclass
class Diagnostics:
    fit_rms_g: float = 0.0  # worst held-out residual of the models used
    fell_back: bool = False  # some stretch had no model that predicted: left at the clip level
    lever_arm_m: list = field(default_factory=list)  # the chosen lever arms (1.5), for diagnostics
    refitted_runs: int = 0  # motion runs the smooth refit replaced (1.7)
    fused: object | None = None  # highg.Fused when the add-on was fused (its alignment, noise)


@dataclass
class Reconstruction:
    """A strategy's answer. `accel_g` is the whole capture's force with the strategy's samples
    written; `stretches` hold the alternatives the interval takes (lever-arm strategies)."""

    strategy: str
    accel_g: np.ndarray
    stretches: list[StretchFit] = field(default_factory=list)
    diagnostics: Diagnostics = field(default_factory=Diagnostics)

    @property
    def modelled(self) -> bool:
        """Some clipped sample was replaced by a model (not left at the clip level)."""
        return self.diagnostics.refitted_runs > 0 or any(f.model != "none" for f in self.stretches)


class Strategy(Protocol):
    name: str

    def reconstruct(self, capture: Capture, clip: ClipReport, base: Reconstruction | None = None) -> Reconstruction | None:
        """`base`: the reconstruction this one starts from (None: the capture as measured)."""

"""The one linear solver of the reconstruction: symmetric positive (semi-)definite normal equations.

Every fit in the clip strategies (moladis-1.5's lever arms, 1.6's constrained lever arms, 1.7's
smooth excess) ends in a normal system whose columns differ in size by orders of magnitude (a
lever arm in m against an offset in g; a spline coefficient scaled by |w|^2), so it is scaled to a
unit diagonal first and a small ridge added: conditioning only, relative to that unit diagonal.
Each strategy names its own ridge in its settings (how flat its system may be: a B-spline penalty
has a null space, a lever-arm fit does not). The firmware port is pipeline_solver.cpp.
"""

from __future__ import annotations

import numpy as np


class ScaledSpd:
    """The scaled system of one normal matrix, kept to solve it for several right-hand sides
    (a strategy that refits under changed constraints only moves the right-hand side)."""

    def __init__(self, normal: np.ndarray, ridge: float) -> None:
        self.scale = scale = 1.0 / np.sqrt(np.maximum(np.diag(normal), 1e-300))
        self.scaled = normal * scale[:, None] * scale[None, :] + ridge * np.eye(len(scale))

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """Raises numpy.linalg.LinAlgError when the scaled system is singular."""
        s = self.scale[:, None] if rhs.ndim == 2 else self.scale
        return np.linalg.solve(self.scaled, rhs * s) * s


def solve_scaled_spd(normal: np.ndarray, rhs: np.ndarray, ridge: float) -> np.ndarray:
    """x with (normal + ridge * diag(normal)) x = rhs, rhs one column (p,) or several (p, k).

    Raises numpy.linalg.LinAlgError when the scaled system is singular."""
    return ScaledSpd(normal, ridge).solve(rhs)

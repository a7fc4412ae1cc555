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
    """The scaled system of one normal matrix (p, p), or of a stack of them (b, p, p), kept to
    solve it for several right-hand sides (a strategy that refits under changed constraints only
    moves the right-hand side). A stack is solved matrix by matrix by the same LAPACK routine, so
    each answer is the one its matrix alone gives."""

    def __init__(self, normal: np.ndarray, ridge: float) -> None:
        self.scale = scale = 1.0 / np.sqrt(np.maximum(normal.diagonal(axis1=-2, axis2=-1), 1e-300))
        self.scaled = normal * scale[..., :, None] * scale[..., None, :] + ridge * identity(normal.shape[-1])
        self.stacked = normal.ndim == 3

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """rhs: (p,) or (p, k) for one matrix, (b, p) or (b, p, k) for a stack.
        Raises numpy.linalg.LinAlgError when a scaled system is singular."""
        if rhs.ndim == self.scaled.ndim:  # several columns
            s = self.scale[..., :, None]
            return np.linalg.solve(self.scaled, rhs * s) * s
        if self.stacked:  # numpy solves a stack of (p, 1) matrices, not of vectors
            return np.linalg.solve(self.scaled, (rhs * self.scale)[..., None])[..., 0] * self.scale
        return np.linalg.solve(self.scaled, rhs * self.scale) * self.scale


_IDENTITIES: dict[int, np.ndarray] = {}


def identity(p: int) -> np.ndarray:
    """np.eye(p), made once (read-only): the solvers add it to thousands of small systems a second."""
    if p not in _IDENTITIES:
        _IDENTITIES[p] = np.eye(p)
        _IDENTITIES[p].flags.writeable = False
    return _IDENTITIES[p]


def solve_scaled_spd(normal: np.ndarray, rhs: np.ndarray, ridge: float) -> np.ndarray:
    """x with (normal + ridge * diag(normal)) x = rhs, rhs one column (p,) or several (p, k).

    Raises numpy.linalg.LinAlgError when the scaled system is singular."""
    return ScaledSpd(normal, ridge).solve(rhs)

"""Independent discus-throw motion generators (see README.md).

Each maps (rng, time grid, release speed) to a Motion: the sensor's world position and
orientation on a fine grid. They were written from the biomechanics alone, without reading the
reconstruction pipeline they are meant to test.
"""

from collections.abc import Callable

import numpy as np

from . import keyframe_ik, perturbed_turn, segment_chain, torque_chain
from .base import Motion

GENERATORS: dict[str, Callable[[np.random.Generator, np.ndarray, float], Motion]] = {
    "segment_chain": segment_chain.motion,
    "perturbed_turn": perturbed_turn.motion,
    "keyframe_ik": keyframe_ik.motion,
    "torque_chain": torque_chain.motion,
}

__all__ = ["GENERATORS", "Motion"]

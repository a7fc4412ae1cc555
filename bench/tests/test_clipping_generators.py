"""The clip reconstruction on a blind generator's throw (needs the bench package's generators)."""

import numpy as np

from moladis.kinematics import pipeline, process_imu
from moladis.kinematics.clip_constrained import ConstrainedFit
from moladis.kinematics.clipping import velocity_left_at_closing_still
from moladis.kinematics.policy import ReconstructionPolicy
from moladis_bench.generator_bench import available_generators, throw_capture


def test_a_poorly_predicting_stretch_is_fitted_to_the_closing_still_and_says_so(monkeypatch):
    """A held-out generator's throw where no lever-arm model predicts held-out samples well
    (moladis-1.6): the fit is made to meet the velocity the closing still implies, so the hand
    is brought (nearly) to rest without a post-hoc rescale, and the result is flagged with a
    wide range."""
    samples, truth = throw_capture("perturbed_turn", available_generators()["perturbed_turn"], 2, "bmi270", 22.0)
    seen = {}

    class Spy(ConstrainedFit):
        def reconstruct(self, capture, clip, base=None):
            out = super().reconstruct(capture, clip, base)
            seen.update(report=out, raw=capture.accel_g, out=out.accel_g, t=capture.time_s, rot=capture.rot,
                        still=capture.still)
            return out

    result = pipeline.process_moladis(samples, policy=ReconstructionPolicy(constrained=Spy()))
    (fit,) = seen["report"].stretches
    assert fit.model.endswith("constrained") and fit.heldout_rms_g > 0.6
    stretch = (fit.start, fit.end)
    left_raw = velocity_left_at_closing_still(seen["raw"], seen["rot"], seen["t"], seen["still"], stretch)
    left = velocity_left_at_closing_still(seen["out"], seen["rot"], seen["t"], seen["still"], stretch)
    assert np.linalg.norm(left_raw) > 3.0 and np.linalg.norm(left) < 0.25 * np.linalg.norm(left_raw)
    assert result.peak_speed_reconstructed and "clip_fit_poor" in result.flags
    assert process_imu(samples).peak_speed_mps == result.peak_speed_mps  # deterministic
    # -7.1 % on the current sensor stage (moladis-1.5 there: worse); left alone the clipped samples give -20 %. The truth lies just
    # above this throw's interval (13 % of the clipped throws are outside theirs, bench/accuracy.md).
    plain = pipeline.process_moladis(samples, reconstruct=False).peak_speed_mps
    error = abs(result.peak_speed_mps / truth.peak_speed_mps - 1)
    assert error < 0.08 and error < 0.4 * abs(plain / truth.peak_speed_mps - 1)

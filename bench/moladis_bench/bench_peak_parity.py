"""Why detected throws' peaks are less accurate than button captures' on our generator (issue 20):
`PYTHONPATH=bench python -m moladis_bench.bench_peak_parity [--seeds 0,1,2,3,4] [--minutes 20]`
prints the table of bench/detection.md "Peak parity (round 8)".

Our sessions (moladis_bench.sessions.own, right hand), every detected throw holding a true release,
|peak - true peak| / true peak (%): as detected (`moladis detect`'s processing) and as a button
capture of the same throw (the simulated 6 s capture, its full opening still). A reversed window
(no opening still: run from its closing still backwards) anchors on 0.2-0.4 s of that still; each
is re-run with one thing of its anchor replaced, to see which one costs the accuracy:
- "+1 s still": the window ending 476 samples later (bench_detection's cause check);
- "true gyro bias": the pipeline's gyro bias = the throw's own (the mean of its simulated
  capture's 0.85 s opening still, the same samples in the session), through the pipeline's
  `gyro_bias_prior_dps` with a 1e-5 dps sigma, so the short still's mean plays no part;
- "tilt of +1 s": the initial orientation from the longer window's still, the rest unchanged
  (the pipeline's `orientation=` hook running its own smoother);
- "tracked bias": the bias the device tracks through the session (still_bias.py, a port of
  continuous.cpp StillBias) where the window is cut (its end + the detector's 48-sample
  lookahead), rounded to counts as a header's calibration.gyro_bias holds it, combined with the
  still's mean by their uncertainties (sigma one count / sqrt 12: the rounding).
"bias off": |estimate - the throw's bias| (dps, vector norm, median) of the reversed window's
still mean and of the tracked bias.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import sys

import numpy as np

from moladis.detect import DEFAULT_SETTINGS, detect_throws, window_samples
from moladis.detect.features import sensor_scales, to_counts
from moladis.kinematics import process_imu, quaternion as quat
from moladis.kinematics.orientation import initial_orientation, smooth_orientation
from moladis.kinematics.pipeline import process_moladis
from moladis.kinematics.stationary import detect_stationary, runs

from .still_bias import tracked_bias_counts

LONGER_STILL_N = 476
TRUE_BIAS_STILL_S = 0.85  # the simulator's opening still is 0.9-1.2 s
PRIOR_EXACT_SIGMA_DPS = 1e-5
SENSOR = "lsm9ds1_16g"


def _opening_still(samples) -> slice:
    period_s = float(np.median(np.diff(samples.time_s)))
    r = runs(detect_stationary(samples.accel_g, samples.gyro_dps, period_s))
    return slice(0, r[0][1] + 1) if r and r[0][0] == 0 else slice(0, max(2, int(0.1 / period_s)))


def _orientation_from(q_start: np.ndarray, has_start: bool):
    """The pipeline's own smoother (every still run re-levels, as for throws), from `q_start`."""
    def orient(q0, gyro_dps, accel_g, dt_s, gyro_range_dps):
        period_s = float(np.median(dt_s))
        still_runs = runs(detect_stationary(accel_g, gyro_dps, period_s))
        gyro_rps = np.radians(gyro_dps)
        q_raw = quat.integrate_gyro(q_start, gyro_rps, dt_s)
        return smooth_orientation(q_raw, accel_g, gyro_rps, dt_s, still_runs if has_start else [])
    return orient


def run_one(seed: int, minutes: float) -> dict:
    from moladis_bench.sessions.own import generate_session

    s = generate_session(seed, minutes, throws=max(4, int(minutes / 2)), hand="right", sensor=SENSOR)
    samples = s.samples
    scales = sensor_scales(SENSOR)
    hits: dict[int, object] = {}
    for d in detect_throws(samples, sensor=SENSOR):
        inside = [i for i, t in enumerate(s.throws) if d.start_s <= t["release_s"] <= d.end_s]
        if inside:
            hits.setdefault(inside[0], d)
    cut_at = sorted({min(len(samples) - 1, d.window.end + DEFAULT_SETTINGS.still_before_n) for d in hits.values()})
    tracked = dict(zip(cut_at, tracked_bias_counts(
        to_counts(samples.gyro_dps, scales.gyro_dps_per_count), to_counts(samples.accel_g, scales.accel_g_per_count),
        gyro_dps_per_count=scales.gyro_dps_per_count, accel_g_per_count=scales.accel_g_per_count,
        odr_hz=1.0 / float(np.median(np.diff(samples.time_s))), at=cut_at)))
    out = dict(seed=seed, det=[], btn=[], rev=dict(det=[], btn=[], longer=[], true_bias=[], tilt=[], tracked=[]),
               still_off_dps=[], tracked_off_dps=[])
    for i, d in hits.items():
        t = s.throws[i]
        truth = t["peak_speed_mps"]

        def err(r, truth=truth) -> float:
            return abs(r.peak_speed_mps - truth) / truth * 100

        btn = err(process_imu(t["button"]))
        out["det"].append(err(d.result))
        out["btn"].append(btn)
        if not d.window.reversed:
            continue
        w = d.window
        short = window_samples(samples, w, reverse=True)
        longer = window_samples(samples, dataclasses.replace(w, end=min(len(samples) - 1, w.end + LONGER_STILL_N)),
                                reverse=True)
        has_start = "no_still_start" not in d.result.flags
        q_short = initial_orientation(short.accel_g[_opening_still(short)].mean(axis=0), None)
        hook = process_moladis(short, orientation=_orientation_from(q_short, has_start))
        if abs(hook.peak_speed_mps - d.result.peak_speed_mps) > 1e-6:
            raise RuntimeError(f"the orientation hook must reproduce the pipeline: {hook.peak_speed_mps} m/s "
                               f"against {d.result.peak_speed_mps} m/s (seed {seed}, throw {i})")
        q_long = initial_orientation(longer.accel_g[_opening_still(longer)].mean(axis=0), None)
        true_bias = t["button"].gyro_dps[: int(TRUE_BIAS_STILL_S / float(np.median(np.diff(t["button"].time_s))))]
        key = min(len(samples) - 1, w.end + DEFAULT_SETTINGS.still_before_n)
        tracked_dps = np.rint(tracked[key]) * scales.gyro_dps_per_count
        rev = out["rev"]
        b_true = true_bias.mean(axis=0)
        out["still_off_dps"].append(float(np.linalg.norm(-short.gyro_dps[_opening_still(short)].mean(axis=0) - b_true)))
        out["tracked_off_dps"].append(float(np.linalg.norm(tracked_dps - b_true)))
        rev["det"].append(out["det"][-1])
        rev["btn"].append(btn)
        rev["longer"].append(err(process_imu(longer)))
        # Reversed, the rate is negated: so is its bias.
        rev["true_bias"].append(err(process_moladis(
            short, gyro_bias_prior_dps=(-true_bias.mean(axis=0), PRIOR_EXACT_SIGMA_DPS))))
        rev["tilt"].append(err(process_moladis(short, orientation=_orientation_from(q_long, has_start))))
        rev["tracked"].append(err(process_moladis(
            short, gyro_bias_prior_dps=(-tracked_dps, scales.gyro_dps_per_count / np.sqrt(12.0)))))
    return out


def _med(x) -> str:
    return f"{statistics.median(x):.2f}" if x else "-"


def _med3(x) -> str:
    return f"{statistics.median(x):.3f}" if x else "-"


def table(rows: list[dict]) -> str:
    out = ["| seed | detected | peak err median % detected | button | reversed n | reversed: detected | button "
           "| +1 s still | true gyro bias | tilt of +1 s | tracked bias | bias off, dps: still mean | tracked |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    keys = ("det", "btn", "longer", "true_bias", "tilt", "tracked")

    def line(label, rs):
        rev = {k: [x for r in rs for x in r["rev"][k]] for k in keys}
        return (f"| {label} | {sum(len(r['det']) for r in rs)} | {_med([x for r in rs for x in r['det']])} "
                f"| {_med([x for r in rs for x in r['btn']])} | {len(rev['det'])} | "
                + " | ".join(_med(rev[k]) for k in keys)
                + f" | {_med3([x for r in rs for x in r['still_off_dps']])} | {_med3([x for r in rs for x in r['tracked_off_dps']])} |")

    out += [line(str(r["seed"]), [r]) for r in rows]
    out.append(line("**all**", rows))
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="bench_peak_parity", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--seeds", default="0,1,2,3,4")
    p.add_argument("--minutes", type=float, default=20.0)
    args = p.parse_args(argv)
    rows = []
    for seed in map(int, args.seeds.split(",")):
        rows.append(run_one(seed, args.minutes))
        print(f"# own seed {seed}: {len(rows[-1]['det'])} detected, {len(rows[-1]['rev']['det'])} reversed",
              file=sys.stderr, flush=True)
    print(table(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Per-generator accuracy: every throw generator through the shared sensor stage and `process_imu`.

`simulator` is our own generator, the one the pipeline's constants were chosen on. The others
(`generators.GENERATORS`, written from discus biomechanics by someone who never saw the
pipeline) are held out: their numbers are a check, never a tuning target.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from moladis.kinematics import SENSOR_MODELS, process_imu, simulate_throw
from .metrics import throw_errors
from moladis.kinematics.pipeline import process_moladis
from moladis.kinematics.sensor_stage import fine_grid, simulate_from_motion
from moladis.kinematics.sensors import SENSOR_PAIRS, split_sensor

SIXTEEN_G = ("lsm9ds1_16g", "bmi270")
UNCLIPPED = ("highg",)
TUNED_ON = ("simulator",)
# Blind generators whose throws were looked at while moladis-1.6/1.7 were designed (1.7's step 7d
# was chosen among six priors on these three). torque_chain arrived after every candidate was
# built and its constants fixed, but its results decided between the last two (|w|^2-scaled or
# plain smooth excess: 6.8 % and 9.3 % max), so it is not pristine either.
SEEN_DURING_DESIGN = ("segment_chain", "perturbed_turn", "keyframe_ik")


def role_of(generator: str) -> str:
    if generator in TUNED_ON:
        return "tuned on"
    if generator in SEEN_DURING_DESIGN:
        return "blind, but seen during the design of moladis-1.7"
    if generator == "torque_chain":
        return "blind, arrived after 1.7's candidates were built (it picked between the last two)"
    return "blind, never seen during the design"
SEED_BASE = 200  # generator throws use their own seeds; the simulator keeps 0..count-1
# Issue 22 withdrew issue 9's interval width target (<= 6 %) for throws that clip 2-3 axes
# (bench/identifiability.md) and asks for coverage >= 90 % in every class: the class table below.
TARGETS = dict(speed_med=2.0, speed_p90=5.0, speed_max=8.0, rmse_med=0.25, unclipped_med=0.5,
               coverage=0.90, width_med=6.0)
# Issue 14: a +-16 g IMU with the high-g add-on, on every generator.
PAIR_TARGETS = dict(speed_med=0.5, speed_max=2.0, rmse_med=0.15)


def available_generators() -> dict:
    """{name: callable or None}; None = our simulator. The others only once the package exists."""
    found: dict = {"simulator": None}
    try:
        from .generators import GENERATORS
    except ImportError:
        return found
    found.update(GENERATORS)
    return found


@dataclass
class ThrowRecord:
    generator: str
    sensor: str
    speed_pct: float
    rmse_m: float
    clipped_ms: float
    covered: bool
    width_pct: float
    unreconstructed_pct: float  # the same capture with the clipped samples left alone
    reconstructed: bool
    clipped_axes: int = 0  # the interval's class (interval_calibration.py) ...
    fused: bool = False  # ... with the add-on's samples used or not
    own_covered: bool = False  # the pipeline's own interval (before the class calibration) held the truth


def throw_capture(generator: str, make, seed: int, sensor: str, speed_mps: float, *, ideal: bool = False):
    """(capture, truth) of one bench throw; `ideal`: the same motion seen by an error-free,
    unsaturated sensor (bench_identifiability's true specific force)."""
    if make is None:
        return simulate_throw(seed, sensor, speed_mps, ideal=ideal)
    model = split_sensor(sensor)[0]
    rng = np.random.default_rng([SEED_BASE + seed, sum(map(ord, generator))])
    t_fine, _ = fine_grid(1.0 / model.odr_hz)
    motion = make(rng, t_fine, speed_mps)
    return simulate_from_motion(motion, sensor, SEED_BASE + seed, ideal=ideal)


def run_generator(generator: str, make, speeds: list[float],
                  sensors=SIXTEEN_G + UNCLIPPED + SENSOR_PAIRS) -> list[ThrowRecord]:
    out = []
    for seed, speed in enumerate(speeds):
        for sensor in sensors:
            samples, truth = throw_capture(generator, make, seed, sensor, speed)
            rng_g = split_sensor(sensor)[0].accel_range_g
            result = process_imu(samples, accel_range_g=rng_g)
            err = throw_errors(result, truth)
            plain = result if samples.highg_g is not None else process_moladis(samples, accel_range_g=rng_g,
                                                                                 reconstruct=False)
            out.append(ThrowRecord(
                generator, sensor, err.peak_speed_pct, err.rmse_m, truth.clipped_ms,
                bool(result.peak_speed_low_mps <= truth.peak_speed_mps <= result.peak_speed_high_mps),
                100.0 * (result.peak_speed_high_mps - result.peak_speed_low_mps) / max(result.peak_speed_mps, 1e-9),
                100.0 * (plain.peak_speed_mps / truth.peak_speed_mps - 1.0), result.peak_speed_reconstructed,
                result.clipped_axes, result.highg_fused,
                bool(result.own_interval_mps[0] <= truth.peak_speed_mps <= result.own_interval_mps[1])))
    return out


def _summary(recs: list[ThrowRecord]) -> dict:
    speed = np.abs([r.speed_pct for r in recs])
    clipped = [r for r in recs if r.clipped_ms > 0]
    return dict(
        n=len(recs), clipped_n=len(clipped),
        clipped_ms=float(np.median([r.clipped_ms for r in clipped])) if clipped else 0.0,
        speed_med=float(np.median(speed)), speed_p90=float(np.percentile(speed, 90)),
        speed_max=float(speed.max()), bias=float(np.median([r.speed_pct for r in recs])),
        rmse_med=float(np.median([r.rmse_m for r in recs])),
        plain_med=float(np.median(np.abs([r.unreconstructed_pct for r in recs]))),
        coverage=float(np.mean([r.covered for r in clipped])) if clipped else float("nan"),
        width_med=float(np.median([r.width_pct for r in clipped])) if clipped else float("nan"),
        width_all_med=float(np.median([r.width_pct for r in recs])),
    )


def render_generators(records: dict[str, list[ThrowRecord]]) -> list[str]:
    t = TARGETS
    lines = [
        "## Per generator (issue 9)",
        "",
        "Every generator's motion goes through the same sensor stage (`sensor_stage.py`) and then "
        "`process_imu`. `simulator` is the one the pipeline's constants were chosen on; every other "
        "generator was written **blind** to the pipeline by a helper from a physics brief; the role "
        "column says which of them the choice of moladis-1.7's step 7d looked at. "
        "\"left alone\" is the same pipeline with the clipped samples not reconstructed (the "
        "reconstruction must not be worse in median). Coverage and width are over the clipped "
        "throws: how often the true peak lies in [peak_speed_low_mps, peak_speed_high_mps], and the "
        "median width in % of the speed.",
        "",
        f"| generator | role | sensors | throws | clipped (median ms) | speed med % (<= {t['speed_med']:g}) | "
        f"p90 % (<= {t['speed_p90']:g}) | max % (<= {t['speed_max']:g}) | bias % | RMSE med m (<= {t['rmse_med']:g}) | "
        f"left alone med % | coverage (>= {t['coverage']:.0%}) | width med % (<= {t['width_med']:g}) | accuracy verdict (the interval is judged pooled, below) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    pooled = []
    for gen, recs in records.items():
        role = role_of(gen)
        for label, sensors in (("+-16 g", SIXTEEN_G), ("unclipped (highg)", UNCLIPPED),
                               ("+-16 g + ADXL375 add-on", SENSOR_PAIRS)):
            sel = [r for r in recs if r.sensor in sensors]
            if not sel:
                continue
            s = _summary(sel)
            if sensors == SIXTEEN_G:
                pooled += [r for r in sel if r.clipped_ms > 0]
                ok = (s["speed_med"] <= t["speed_med"] and s["speed_p90"] <= t["speed_p90"]
                      and s["speed_max"] <= t["speed_max"] and s["rmse_med"] <= t["rmse_med"]
                      and s["speed_med"] <= s["plain_med"])
            elif sensors == SENSOR_PAIRS:
                p = PAIR_TARGETS
                ok = s["speed_med"] <= p["speed_med"] and s["speed_max"] <= p["speed_max"] and s["rmse_med"] <= p["rmse_med"]
            else:
                ok = s["speed_med"] <= t["unclipped_med"]
            cov = "-" if np.isnan(s["coverage"]) else f"{s['coverage']:.0%} of {s['clipped_n']}"
            width = "-" if np.isnan(s["width_med"]) else f"{s['width_med']:.2f}"
            lines.append(
                f"| {gen} | {role} | {label} | {s['n']} | {s['clipped_ms']:.0f} ({s['clipped_n']} clipped) | "
                f"{s['speed_med']:.2f} | {s['speed_p90']:.2f} | {s['speed_max']:.2f} | {s['bias']:+.2f} | "
                f"{s['rmse_med']:.3f} | {s['plain_med']:.2f} | {cov} | {width} | {'pass' if ok else 'FAIL'} |")
    p = PAIR_TARGETS
    lines += ["", f"The add-on rows (issue 14: {', '.join(SENSOR_PAIRS)}; the IMU's samples are the very ones "
              "of the +-16 g row above, plus an ADXL375 with its datasheet noise (0.10 g), the 0.5 % scale and "
              "0.05 g offset a bench calibration leaves, ~2 degrees per axis of mounting rotation and a lever "
              "arm of 22 mm (+-4-8 mm) beside the IMU; rotation, offset and lever arm are estimated by the "
              "pipeline's alignment, highg.py) have their own targets: median <= "
              f"{p['speed_med']:g} %, max <= {p['speed_max']:g} %, RMSE median <= {p['rmse_med']:g} m. "
              "Their \"left alone\" column is the same result (nothing left to reconstruct). Their interval is "
              "the fused measurement's noise, the alignment residual beyond it, and two sigma of the add-on's "
              "calibrated 0.5 % sensitivity error per axis (highg.scale_doubt_mps)."]
    if pooled:
        cov = float(np.mean([r.covered for r in pooled]))
        width = float(np.median([r.width_pct for r in pooled]))
        lines += ["", f"Interval over the clipped +-16 g throws of all generators ({len(pooled)}): coverage "
                  f"{cov:.0%}, median width {width:.2f} % (issue 9's <= 6 % width target is withdrawn by "
                  "issue 22 for throws that clip 2-3 axes; the interval is judged by class, below)."]
    lines += ["", *render_classes(records)]
    if len(records) == 1:
        lines += ["", "Only our own simulator is here: the held-out generators "
                  "(`bench/moladis_bench/generators/`) were not in this tree when this was run."]
    return lines


def render_classes(records: dict[str, list[ThrowRecord]]) -> list[str]:
    """Issue 22: coverage and median width by class of throw, per generator, on these seeds (0-23,
    none of which the interval calibration saw: it used seeds 300+, bench/interval.md)."""
    from .bench_interval import MIN_CLASS_THROWS, TARGET_COVERAGE, twins_half_range_pct

    twins = twins_half_range_pct(Path(__file__).resolve().parents[2] / "bench")
    lines = ["## The interval by class of throw (issue 22)", "",
             "Class = accelerometer axes the IMU clipped on, with or without the add-on fused; sensors "
             f"{', '.join(SIXTEEN_G + SENSOR_PAIRS)}. These seeds were never seen by the interval's calibration "
             "(`moladis bench interval`, bench/interval.md), so every row is held out. Twins width: twice the class's "
             "median identifiability half-range (bench/identifiability.md). \"own\": the pipeline's interval before "
             f"the class calibration (moladis-1.7's). Target: cover >= {TARGET_COVERAGE:.0%} in every class with "
             f">= {MIN_CLASS_THROWS} throws.", "",
             "| generator | class | throws | cover | width med % | twins width med % | own cover | verdict |",
             "|---|---|---|---|---|---|---|---|"]
    judged, failed = 0, []
    for gen, recs in records.items():
        sel = [r for r in recs if r.sensor in SIXTEEN_G + SENSOR_PAIRS]
        for fused in (False, True):
            for axes in range(4):
                cls = [r for r in sel if (r.clipped_axes, r.fused) == (axes, fused)]
                if not cls:
                    continue
                cov = float(np.mean([r.covered for r in cls]))
                name = f"{axes} axes" + (" + add-on" if fused else "")
                tw = twins.get(axes) if axes and not fused else None
                if len(cls) >= MIN_CLASS_THROWS:
                    judged += 1
                    verdict = "pass" if cov >= TARGET_COVERAGE else "FAIL"
                    if verdict == "FAIL":
                        failed.append(f"{gen} {name}")
                else:
                    verdict = f"(< {MIN_CLASS_THROWS} throws)"
                lines.append(f"| {gen} | {name} | {len(cls)} | {cov:.0%} | "
                             f"{float(np.median([r.width_pct for r in cls])):.2f} | "
                             f"{'-' if tw is None else f'{2 * tw:.2f}'} | "
                             f"{float(np.mean([r.own_covered for r in cls])):.0%} | {verdict} |")
    lines += ["", f"Classes judged: {judged}; below the target: {', '.join(failed) if failed else 'none'}."]
    return lines

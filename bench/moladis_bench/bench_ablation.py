"""`moladis bench ablation`: what each reconstruction strategy is worth (issue 22, item 1).

Every ±16 g throw of every generator is processed by the full policy and by the policy with one
strategy taken out (the strategy answers "nothing found", so the policy falls through to the next
rule, exactly as it does on a capture where that strategy does not apply). Per variant and per
class of throw (clipped axes), the table gives the speed error and how often the interval held
the truth. A strategy earns its place when taking it out makes some class worse on the blind
generators, not only on our simulator. Writes bench/ablation.md.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import os
import platform
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from moladis.kinematics import PIPELINE_VERSION
from moladis.kinematics.clip_constrained import ConstrainedFit
from moladis.kinematics.clip_leverarm import LeverArmFit
from moladis.kinematics.clip_smooth import SmoothRefit
from moladis.kinematics.clipping import merged_stretches
from moladis.kinematics.pipeline import process_moladis
from moladis.kinematics.policy import ReconstructionPolicy
from moladis.kinematics.reconstruction import Diagnostics, Reconstruction, StretchFit
from moladis.kinematics.sensors import split_sensor

from .bench_interval_windows import cut_after
from .generator_bench import SIXTEEN_G, available_generators, role_of, throw_capture

SPEED_RANGE_MPS = (12.0, 26.0)


class WithoutSmooth(SmoothRefit):
    """1.7 refits nothing: the number comes from 1.6 / 1.5."""

    def reconstruct(self, capture, clip, base=None):
        return Reconstruction(self.name, (capture.accel_g if base is None else base.accel_g).copy())


class WithoutConstrained(ConstrainedFit):
    """1.6 fits no stretch: 1.5 takes every stretch (as on a run without a closing still)."""

    def reconstruct(self, capture, clip, base=None):
        fixed = (capture.accel_g if base is None else base.accel_g).copy()
        stretches = [StretchFit(start=s, end=e, model="none", heldout_rms_g=float("nan"))
                     for s, e in merged_stretches(clip.mask, capture.time_s)]
        return Reconstruction(self.name, fixed, stretches)


class WithoutLeverArm(LeverArmFit):
    """1.5 fits nothing: stretches 1.6 could not take stay at the clip level."""

    def reconstruct(self, capture, clip, base=None, only=None):
        fixed = (capture.accel_g if base is None else base.accel_g).copy()
        spans = only if only is not None else merged_stretches(clip.mask, capture.time_s)
        stretches = [StretchFit(start=s, end=e, model="none", heldout_rms_g=float("nan")) for s, e in spans]
        return Reconstruction(self.name, fixed, stretches, Diagnostics(fell_back=bool(stretches)))


VARIANTS: dict[str, dict] = {
    "full policy": {},
    "without 1.7 smooth refit": dict(policy=ReconstructionPolicy(smooth=WithoutSmooth())),
    "without 1.6 constrained fit": dict(policy=ReconstructionPolicy(constrained=WithoutConstrained())),
    "without 1.5 lever-arm fit": dict(policy=ReconstructionPolicy(unconstrained=WithoutLeverArm())),
    "no reconstruction": dict(reconstruct=False),
}


# The second scenario: the same throw cut this long after its release (no closing still), as a
# detected window that timed out or a fixed window that ends in the follow-through. Only here does
# number rule 4 (1.5, stretches without a closing still) have anything to do.
CUT_AFTER_RELEASE_S = 0.5
SCENARIOS = ("whole capture", f"cut {CUT_AFTER_RELEASE_S:g} s after release")


@dataclass
class Row:
    generator: str
    scenario: str
    variant: str
    clipped_axes: int
    error_pct: float  # signed
    covered: bool
    width_pct: float


def release_speeds(count: int) -> list[float]:
    lo, hi = SPEED_RANGE_MPS
    return [lo + (hi - lo) * (i + 0.5) / count for i in range(count)]


def run(generators: dict, throws: int) -> list[Row]:
    rows = []
    for gen, make in generators.items():
        for seed, speed in enumerate(release_speeds(throws)):
            for sensor in SIXTEEN_G:
                whole, truth = throw_capture(gen, make, seed, sensor, speed)
                range_g = split_sensor(sensor)[0].accel_range_g
                cut = cut_after(whole, truth.peak_time_s + CUT_AFTER_RELEASE_S)
                for (scenario, samples), (variant, kwargs) in itertools.product(
                        zip(SCENARIOS, (whole, cut)), VARIANTS.items()):
                    r = process_moladis(samples, accel_range_g=range_g, **kwargs)
                    rows.append(Row(gen, scenario, variant, r.clipped_axes,
                                    100.0 * (r.peak_speed_mps / truth.peak_speed_mps - 1.0),
                                    bool(r.peak_speed_low_mps <= truth.peak_speed_mps <= r.peak_speed_high_mps),
                                    100.0 * (r.peak_speed_high_mps - r.peak_speed_low_mps) / max(r.peak_speed_mps, 1e-9)))
    return rows


def _stats(sel: list[Row]) -> tuple[float, float, float, float, float]:
    err = np.abs([r.error_pct for r in sel])
    return (float(np.median(err)), float(np.percentile(err, 90)), float(err.max()),
            float(np.mean([r.covered for r in sel])), float(np.median([r.width_pct for r in sel])))


def _table(rows: list[Row], label: str) -> list[str]:
    out = [f"| {label} | capture | clipped axes | variant | throws | error median % | p90 % | max % | "
           "p90 vs full (points) | cover | width median % |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, scenario, axes in itertools.product(dict.fromkeys(r.generator for r in rows), SCENARIOS, range(4)):
        per = {v: [r for r in rows if (r.generator, r.scenario, r.clipped_axes, r.variant) == (name, scenario, axes, v)]
               for v in VARIANTS}
        if not per["full policy"]:
            continue
        full_p90 = _stats(per["full policy"])[1]
        for v in VARIANTS:
            med, p90, worst, cover, width = _stats(per[v])
            out.append(f"| {name} | {scenario} | {axes} | {v} | {len(per[v])} | {med:.2f} | {p90:.2f} | {worst:.2f} | "
                       f"{p90 - full_p90:+.2f} | {cover:.0%} | {width:.1f} |")
    return out


def render(rows: list[Row], throws: int, seconds: float) -> str:
    load = os.getloadavg()[0]
    gens = list(dict.fromkeys(r.generator for r in rows))
    blind = [dataclasses.replace(r, generator="blind, pooled") for r in rows if r.generator != "simulator"]
    out = [
        "# Reconstruction ablation",
        "",
        f"Written by `moladis bench ablation` (`python -m moladis_bench.bench_ablation --throws {throws}`) ({PIPELINE_VERSION}): {throws} "
        f"throws per generator at 12-26 m/s on each ±16 g model ({', '.join(SIXTEEN_G)}), the same captures "
        "through every variant, once whole and once cut "
        f"{CUT_AFTER_RELEASE_S:g} s after the release (no closing still: only there does 1.5 have stretches to "
        "fit). A variant takes one strategy out of the policy (policy.py): the strategy then "
        "finds nothing and the policy falls through to its next rule, as on a capture where that strategy does "
        "not apply. The interval is the calibrated one (interval_calibration.py, calibrated on the full policy), "
        "so a variant's coverage says whether the shipped interval would still hold without that strategy.",
        "",
        "Generators: " + "; ".join(f"`{g}` ({role_of(g)})" for g in gens) + ".",
        "",
        "## Blind generators, pooled (every generator but `simulator`)",
        "",
        *(_table(blind, "generators") if blind else ["(none available: install the bench package's blind generators)"]),
        "",
        "## Per generator",
        "",
        *_table(rows, "generator"),
        "",
        f"Machine: {platform.machine()}, Python {sys.version.split()[0]}; 1-minute load average {load:.1f} at the "
        f"end; the run took {seconds / 60:.1f} min (accuracy only: load does not move it).",
        "",
    ]
    return "\n".join(out)


QUICK_THROWS = 2


def main(out: str | None = None, quick: bool = False) -> int:
    """`moladis bench ablation [--quick] [--out FILE]`."""
    args = ["--throws", str(QUICK_THROWS)] if quick else []
    return cli_main(args + (["--out", out] if out else []))


def cli_main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m moladis_bench.bench_ablation", description=__doc__.splitlines()[0])
    parser.add_argument("--throws", type=int, default=12, help="throws per generator and sensor model")
    parser.add_argument("--generators", help="comma-separated subset (default: every available one)")
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parents[2] / "bench" / "ablation.md")
    args = parser.parse_args(argv)
    gens = available_generators()
    if args.generators:
        wanted = args.generators.split(",")
        unknown = [g for g in wanted if g not in gens]
        if unknown:
            parser.error(f"unknown generator(s) {unknown}; expected some of {sorted(gens)}")
        gens = {g: gens[g] for g in wanted}
    start = time.monotonic()
    rows = run(gens, args.throws)
    text = render(rows, args.throws, time.monotonic() - start)
    Path(args.out).write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(cli_main())

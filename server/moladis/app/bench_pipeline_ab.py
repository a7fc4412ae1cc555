"""Decode and constrained fit of another tree against this one, in ONE process, on the same inputs.

    .venv/bin/python -m moladis.app.bench_pipeline_ab --base <other tree>/server/moladis [--repeat 10]

Two processes side by side on a loaded 2-core machine differ by +-20 % from run to run (issue 25
round 6). Here the other tree's frames/stream.py and kinematics/clip_constrained.py are loaded as
modules of this package, fed the very inputs this tree's pipeline hands them (the bench's
captures, bench.simulated_logs), checked to give the same outputs (bit for bit, or within `--rtol` with every decision the same:
bench_pipeline_compare.differences), and timed
alternately: min of 3 x `--repeat` runs each, thread CPU. Only those two modules are compared;
everything they import is this tree's.
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
import time
from pathlib import Path

import numpy as np

from moladis.app.bench_pipeline_compare import differences, plain


def _load(name: str, path: Path):  # noqa: ANN202 - a module
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def _best_ms(func, repeat: int) -> float:  # noqa: ANN001
    times = []
    for _ in range(repeat):
        c0 = time.thread_time()
        func()
        times.append(time.thread_time() - c0)
    return min(times) * 1000


def _pair(old, new, repeat: int) -> tuple[float, float]:  # noqa: ANN001
    o = n = float("inf")
    for _ in range(3):  # alternated, so both see the same moments of the machine's load
        o = min(o, _best_ms(old, repeat))
        n = min(n, _best_ms(new, repeat))
    return o, n


def _fit_outcome(rec):  # noqa: ANN001, ANN202 - a Reconstruction
    """What a reconstruction decided and computed, as plain values (bench_pipeline_compare.plain)."""
    return plain({"accel_g": rec.accel_g, "stretches": [
        {"model": f.model, "heldout_rms_g": f.heldout_rms_g, "alternatives": f.alternatives} for f in rec.stretches]})


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--base", required=True, type=Path, help="the other tree's server/moladis directory")
    parser.add_argument("--repeat", type=int, default=10)
    parser.add_argument("--captures", type=int, default=8)
    parser.add_argument("--rtol", type=float, default=0.0,
                        help="the fit's numbers may differ by this, relative (0: bit for bit); its decisions never")
    args = parser.parse_args(argv)
    import moladis.frames.stream as stream_now
    import moladis.kinematics.clip_constrained as fit_now
    from moladis.app import bench
    from moladis.app.crud.throws import decode_and_process

    fit_base = _load("moladis.kinematics._ab_clip_constrained", args.base / "kinematics" / "clip_constrained.py")
    stream_base = _load("moladis.frames._ab_stream", args.base / "frames" / "stream.py")
    logs = bench.simulated_logs(args.captures)
    inputs = []
    original = fit_now.ConstrainedFit.reconstruct

    def grab(self, capture, clip, base=None):  # noqa: ANN001, ANN202
        inputs.append((capture, clip))
        return original(self, capture, clip, base)

    fit_now.ConstrainedFit.reconstruct = grab
    try:
        for log in logs:
            decode_and_process(log)
    finally:
        fit_now.ConstrainedFit.reconstruct = original
    old_fit, new_fit = fit_base.ConstrainedFit(), fit_now.ConstrainedFit()
    fit_ms = []
    worst = [0.0, "-"]
    for capture, clip in inputs:
        a, b = old_fit.reconstruct(capture, clip), new_fit.reconstruct(capture, clip)
        found = differences(_fit_outcome(a), _fit_outcome(b), "reconstruct", args.rtol, worst)
        if found:
            print(f"ConstrainedFit: the two trees' reconstructions differ: {found[:5]}", file=sys.stderr)
            return 1
        fit_ms.append(_pair(lambda: old_fit.reconstruct(capture, clip), lambda: new_fit.reconstruct(capture, clip),
                            args.repeat))
    decode_ms = []
    for log in logs:
        if stream_base.decode_capture_log(log).raw != stream_now.decode_capture_log(log).raw:
            print("decode_capture_log: the two trees' samples differ", file=sys.stderr)
            return 1
        decode_ms.append(_pair(lambda: stream_base.decode_capture_log(log), lambda: stream_now.decode_capture_log(log),
                               args.repeat))
    print(f"ConstrainedFit: largest relative difference {worst[0]:.3g} ({worst[1]}), no decision differs")
    print("| part | runs | base ms | this tree ms | ratio |\n|---|---:|---:|---:|---:|")
    for name, pairs in (("ConstrainedFit.reconstruct (same stretch rows and alternatives)", fit_ms),
                        ("decode_capture_log (same samples)", decode_ms)):
        old, new = np.array(pairs).T if pairs else (np.zeros(1), np.zeros(1))
        ratio = new.sum() / old.sum() if old.sum() > 0 else float("nan")
        print(f"| {name} | {len(pairs)} x {3 * args.repeat} | {old.mean():.2f} | {new.mean():.2f} | {ratio:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())

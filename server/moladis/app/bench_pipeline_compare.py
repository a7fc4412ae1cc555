"""Two trees' pipeline results on many captures: equal within a relative tolerance, no decision flipped.

    # each tree dumps its results (the other tree through PYTHONPATH=<tree>/server, this file by path)
    .venv/bin/python server/moladis/app/bench_pipeline_compare.py dump A.pkl [--seeds 0:100]
    PYTHONPATH=/tmp/base/server .venv/bin/python server/moladis/app/bench_pipeline_compare.py dump B.pkl
    .venv/bin/python server/moladis/app/bench_pipeline_compare.py compare B.pkl A.pkl [--rtol 1e-9]

A change that is exact only within rounding (issue 25's batched constrained fit: padded stacks
meet other BLAS kernel shapes) must show that no number moves beyond `--rtol` and that no discrete
outcome changes: every flag, string, integer, boolean, array shape and dict key of the pipeline's
result, and inside the constrained fit (moladis-1.6) each stretch's chosen candidate, its set of
alternatives (which fits succeeded) and their rows. Captures: the bench's upload logs through the
whole upload path (decode_and_process), and `simulate_throw(seed, sensor)` for each seed and
sensor through process_imu. Exit 1 on any difference, with where it is.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import pickle
import sys

import numpy as np

SENSORS = ("lsm9ds1_8g", "lsm9ds1_16g")


def plain(value):  # noqa: ANN001, ANN201 - any result
    """Dataclasses, dicts and sequences as plain dicts and lists (picklable without this tree's classes)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {"<" + type(value).__name__ + ">": True,
                **{f.name: plain(getattr(value, f.name)) for f in dataclasses.fields(value)}}
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return np.array(value)
    if isinstance(value, np.generic):
        return value.item()
    return value


def dump(path: str, seeds: range, sensors: tuple[str, ...]) -> int:
    from moladis.app import bench
    from moladis.app.crud.throws import decode_and_process
    from moladis.kinematics import process_imu, simulate_throw
    from moladis.kinematics import clip_constrained

    fits: list = []
    original = clip_constrained.ConstrainedFit.reconstruct

    def recording(self, capture, clip, base=None):  # noqa: ANN001, ANN202
        out = original(self, capture, clip, base)
        fits.append(plain({"accel_g": out.accel_g, "stretches": [
            {"span": (f.start, f.end), "model": f.model, "heldout_rms_g": f.heldout_rms_g,
             "scores": getattr(f, "scores", None), "alternatives": getattr(f, "alternatives", None),
             "unexplained_mps": getattr(f, "unexplained_mps", None)} for f in out.stretches]}))
        return out

    clip_constrained.ConstrainedFit.reconstruct = recording
    results = {}
    try:
        for i, log in enumerate(bench.simulated_logs(8)):
            fits.clear()
            processed = decode_and_process(log)
            results[f"bench log {i}"] = {"result": plain(processed.result), "fits": list(fits)}
        for sensor in sensors:
            for seed in seeds:
                fits.clear()
                samples, _ = simulate_throw(seed, sensor)
                model = simulate_sensor_range(sensor)
                with np.errstate(all="ignore"):
                    result = process_imu(samples, accel_range_g=model)
                results[f"{sensor} seed {seed}"] = {"result": plain(result), "fits": list(fits)}
    finally:
        clip_constrained.ConstrainedFit.reconstruct = original
    with open(path, "wb") as f:
        pickle.dump(results, f)
    clipped = sum(1 for r in results.values() if r["fits"])
    print(f"{len(results)} captures, {clipped} through the constrained fit, written to {path}")
    return 0


def simulate_sensor_range(sensor: str) -> float:
    from moladis.kinematics.sensors import split_sensor

    return float(split_sensor(sensor)[0].accel_range_g)


def differences(a, b, where: str, rtol: float, worst: list) -> list[str]:  # noqa: ANN001
    """Where `a` and `b` differ beyond `rtol` (numbers) or at all (anything discrete); `worst`
    collects [largest relative difference, where]."""
    if type(a) is not type(b) and not (isinstance(a, (int, float)) and isinstance(b, (int, float))
                                      and type(a) is not bool and type(b) is not bool):
        return [f"{where}: {type(a).__name__} vs {type(b).__name__}"]
    if isinstance(a, dict):
        if list(a) != list(b):
            return [f"{where}: keys {sorted(set(a) ^ set(b))} in one only (or reordered)"]
        return [d for k in a for d in differences(a[k], b[k], f"{where}.{k}", rtol, worst)]
    if isinstance(a, list):
        if len(a) != len(b):
            return [f"{where}: {len(a)} vs {len(b)} items"]
        return [d for i, (x, y) in enumerate(zip(a, b)) for d in differences(x, y, f"{where}[{i}]", rtol, worst)]
    if isinstance(a, np.ndarray):
        if a.shape != b.shape or a.dtype != b.dtype:
            return [f"{where}: array {a.dtype}{a.shape} vs {b.dtype}{b.shape}"]
        if a.dtype.kind != "f":
            return [] if np.array_equal(a, b) else [f"{where}: {int(np.sum(a != b))} entries differ"]
        if not np.array_equal(np.isnan(a), np.isnan(b)):
            return [f"{where}: NaN in different places"]
        ok = ~np.isnan(a)
        rel = np.abs(a[ok] - b[ok]) / np.maximum(np.maximum(np.abs(a[ok]), np.abs(b[ok])), 1e-300)
        rel = np.where(a[ok] == b[ok], 0.0, rel)
        top = float(rel.max(initial=0.0))
        if top > worst[0]:
            worst[:] = [top, where]
        return [] if top <= rtol else [f"{where}: relative difference {top:.3g} > {rtol:g}"]
    if isinstance(a, float) and not isinstance(a, bool):
        if math.isnan(a) or math.isnan(b):
            return [] if math.isnan(a) and math.isnan(b) else [f"{where}: {a!r} vs {b!r}"]
        rel = 0.0 if a == b else abs(a - b) / max(abs(a), abs(b))
        if rel > worst[0]:
            worst[:] = [rel, where]
        return [] if rel <= rtol else [f"{where}: {a!r} vs {b!r} (relative {rel:.3g})"]
    return [] if a == b else [f"{where}: {a!r} vs {b!r}"]


def compare(base_path: str, new_path: str, rtol: float) -> int:
    with open(base_path, "rb") as f:
        base = pickle.load(f)
    with open(new_path, "rb") as f:
        new = pickle.load(f)
    worst = [0.0, "-"]
    found = differences(base, new, "", rtol, worst)
    fits = sum(len(r["fits"]) for r in base.values())
    stretches = sum(len(fit["stretches"]) for r in base.values() for fit in r["fits"])
    print(f"| captures | constrained fits | stretches | bit-identical | largest relative difference | where | beyond {rtol:g} or discrete |")
    print("|---:|---:|---:|---|---:|---|---:|")
    print(f"| {len(base)} | {fits} | {stretches} | {'yes' if worst[0] == 0.0 and not found else 'no'} "
          f"| {worst[0]:.3g} | {worst[1]} | {len(found)} |")
    for line in found[:40]:
        print(line, file=sys.stderr)
    return 1 if found else 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    d = sub.add_parser("dump")
    d.add_argument("path")
    d.add_argument("--seeds", default="0:60", help="start:stop of simulate_throw's seeds")
    d.add_argument("--sensors", default=",".join(SENSORS))
    c = sub.add_parser("compare")
    c.add_argument("base")
    c.add_argument("new")
    c.add_argument("--rtol", type=float, default=1e-9)
    args = parser.parse_args(argv)
    if args.command == "dump":
        start, stop = (int(v) for v in args.seeds.split(":"))
        return dump(args.path, range(start, stop), tuple(args.sensors.split(",")))
    return compare(args.base, args.new, args.rtol)


if __name__ == "__main__":
    sys.exit(main())

"""Where an upload's decode + pipeline CPU goes, stage by stage, without a profiler.

    .venv/bin/python -m moladis.app.bench_pipeline [--captures 8] [--repeat 5]

The bench's own captures (bench.simulated_logs: simulate_throw(700 + i), LSM9DS1 +-16 g, 2,856
samples) through `crud.throws.decode_and_process`, each `--repeat` times. Every named stage is
wrapped with time.thread_time() (nested stages count inside their parent too); per capture the
run with the median total is kept, and the table shows the mean over the captures of those
runs. cProfile's per-call overhead inflates code made of many small numpy calls several-fold
(issue 25 round 6), so these are plain thread CPU figures. No database.

Compare two trees by running this file with PYTHONPATH=<git archive of the other>/server beside
this one, at the same time, so both see the same machine load; only same-run ratios mean much.
Run it from outside the tree (e.g. /tmp): with `-m`, the current directory comes first on sys.path.

`--numpy-ab`: one process, each capture run alternately with issue 25 round 9's compiled loops
switched off (the numpy references: quaternion.COMPILED_ROTATIONS, integration.COMPILED,
clip_smooth.COMPILED, and the decoded raw rows unpacked at once, as the decoder did before
frames.model.RawRows) and on; the median of each over `--repeat` runs, so both see the same load.
"""

from __future__ import annotations

import argparse
import collections
import importlib
import sys
import time

import numpy as np

STAGES = (  # (module, attribute holding the function or class, method or None, label)
    ("moladis.app.crud.throws", "decode_capture_log", None, "frame decode + CRC"),
    ("moladis.app.crud.throws", "check_capture", None, "bounds check of the capture"),
    ("moladis.app.crud.throws", "session_to_imu", None, "counts -> calibrated units"),
    ("moladis.app.crud.throws", "process_imu", None, "pipeline (all of it)"),
    ("moladis.kinematics.pipeline", "detect_clipping", None, "  clip detection"),
    ("moladis.kinematics.pipeline", "detect_stationary", None, "  stationary detection"),
    ("moladis.kinematics.quaternion", "integrate_gyro", None, "  gyro integration"),
    ("moladis.kinematics.pipeline", "smooth_orientation", None, "  orientation smoother"),
    ("moladis.kinematics.clip_constrained", "ConstrainedFit", "reconstruct", "  constrained lever arms (1.6)"),
    ("moladis.kinematics.clip_smooth", "SmoothRefit", "reconstruct", "  smooth refit (1.7)"),
    ("moladis.kinematics.pipeline", "_trajectory", None, "  trajectories (ZUPT + position)"),
    ("moladis.kinematics.policy", "peak_interval", None, "  peak interval"),
    ("moladis.app.crud.throws", "check_result", None, "bounds check of the result"),
)


def _wrap(spent: dict[str, float]):  # noqa: ANN202 - returns the undo
    undo = []
    for module_name, attr, method, label in STAGES:
        owner = importlib.import_module(module_name)
        if method is not None:
            owner = getattr(owner, attr)
            attr = method
        func = getattr(owner, attr)

        def timed(*a, _func=func, _label=label, **k):  # noqa: ANN002, ANN003, ANN202
            c0 = time.thread_time()
            try:
                return _func(*a, **k)
            finally:
                spent[_label] += time.thread_time() - c0

        undo.append((owner, attr, func))
        setattr(owner, attr, timed)
    return lambda: [setattr(owner, attr, func) for owner, attr, func in reversed(undo)]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--captures", type=int, default=8)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--numpy-ab", action="store_true", help="numpy references vs compiled, alternately")
    args = parser.parse_args(argv)
    from moladis.app import bench
    from moladis.app.crud import throws

    logs = bench.simulated_logs(args.captures)
    for log in logs[:2]:
        throws.decode_and_process(log)  # warm-up (imports, caches)
    if args.numpy_ab:
        return _numpy_ab(logs, args.repeat)
    spent: dict[str, float] = collections.defaultdict(float)
    undo = _wrap(spent)
    try:
        totals, stages = [], collections.defaultdict(list)
        for log in logs:
            runs = []
            for _ in range(args.repeat):
                spent.clear()
                c0 = time.thread_time()
                throws.decode_and_process(log)
                runs.append((time.thread_time() - c0, dict(spent)))
            runs.sort(key=lambda run: run[0])
            total, parts = runs[len(runs) // 2]
            totals.append(total * 1000)
            for _, _, _, label in STAGES:
                stages[label].append(parts.get(label, 0.0) * 1000)
    finally:
        undo()
    print(f"decode + pipeline, {len(logs)} captures x {args.repeat}: thread CPU per capture, median run "
          f"{np.median(totals):.2f} ms (mean {np.mean(totals):.2f}, min {min(totals):.2f}, max {max(totals):.2f})\n")
    print("| stage | thread CPU ms (mean over captures) |\n|---|---:|")
    for _, _, _, label in STAGES:
        print(f"| {label} | {np.mean(stages[label]):.2f} |")
    return 0


def _numpy_ab(logs: list[bytes], repeat: int) -> int:
    from moladis.app.crud import throws
    from moladis.kinematics import clip_smooth, integration, quaternion

    decode = throws.decode_capture_log

    def decode_unpacked(log: bytes):  # noqa: ANN202 - the decoder's cost before RawRows
        session = decode(log)
        session.raw._list()
        return session

    def switch(on: bool) -> None:
        quaternion.COMPILED_ROTATIONS = integration.COMPILED = clip_smooth.COMPILED = on
        throws.decode_capture_log = decode if on else decode_unpacked

    spent = {False: [], True: []}
    try:
        for log in logs:
            runs = {False: [], True: []}
            for _ in range(repeat):
                for on in (False, True):
                    switch(on)
                    c0 = time.thread_time()
                    throws.decode_and_process(log)
                    runs[on].append((time.thread_time() - c0) * 1000)
            for on in runs:
                spent[on].append(float(np.median(runs[on])))
    finally:
        switch(True)
    off, on = np.median(spent[False]), np.median(spent[True])
    print(f"decode + pipeline, {len(logs)} captures x {repeat}, alternately in one process: thread CPU per "
          f"capture (median over captures of each one's median run)\n")
    print("| configuration | ms | ratio |\n|---|---:|---:|")
    print(f"| numpy references (round 9's switches off) | {off:.2f} | 1.00 |")
    print(f"| compiled (as shipped) | {on:.2f} | {on / off:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())

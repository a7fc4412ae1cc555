"""What one upload's processing costs against its sample count (issue 24, row 7).

    .venv/bin/python bench/pipeline_cost.py [--repeats 1,2,4,8,16] [--write bench/pipeline_cost.md]

Builds captures of k back-to-back simulated throws (seeded: simulate_throw(1), k = 1 is the
spec's 6 s, 476 Hz capture), encodes each as a capture log and times the server's own path,
crud.throws.decode_and_process (codec, bounds, pipeline), best of two runs in this process. The
last column divides each row's cost per sample by the 1x row's: 1.0 everywhere is linear.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "server"))

from moladis.app.crud.bounds import MAX_IMU_SAMPLES  # noqa: E402
from moladis.app.crud.errors import CaptureLogError  # noqa: E402
from moladis.app.crud.throws import decode_and_process  # noqa: E402
from moladis.frames import capture_log_from_imu  # noqa: E402
from moladis.kinematics import ImuSamples, simulate_throw  # noqa: E402


def repeated_capture(k: int, seed: int = 1) -> bytes:
    one, _truth = simulate_throw(seed)
    step_s = float(np.median(np.diff(one.time_s)))
    span_s = float(one.time_s[-1] - one.time_s[0]) + step_s
    time_s = np.concatenate([one.time_s + i * span_s for i in range(k)])
    tile = lambda a: None if a is None else np.concatenate([a] * k)  # noqa: E731
    samples = ImuSamples(time_s=time_s, accel_g=tile(one.accel_g), gyro_dps=tile(one.gyro_dps), mag_uT=tile(one.mag_uT))
    return capture_log_from_imu(samples, sensor_model="LSM9DS1")


def best_of(fn, runs: int = 2) -> tuple[float, str]:  # noqa: ANN001
    """CPU seconds, and the answer: stored, or the 422's code (the cost until it counts too)."""
    out, answer = [], "stored"
    for _ in range(runs):
        t0 = time.process_time()
        try:
            fn()
        except CaptureLogError as exc:
            answer = f"422 {exc.code}"
        out.append(time.process_time() - t0)
    return min(out), answer


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", default="1,2,4,8,16")
    parser.add_argument("--seeds", default="1,2", help="simulate_throw seeds: 1 is not clipped, 2 is (+-16 g)")
    parser.add_argument("--write", type=Path, default=None)
    args = parser.parse_args()
    tables = [table_for(seed, [int(x) for x in args.repeats.split(",")]) for seed in (int(x) for x in args.seeds.split(","))]
    text = "\n\n".join(tables)
    print(text)
    print(f"\nupload cap: {MAX_IMU_SAMPLES:,} IMU samples (crud/bounds.py)")
    if args.write:
        head = (Path(args.write).read_text().split("<!-- table -->")[0] if Path(args.write).exists() else "")
        Path(args.write).write_text(head + "<!-- table -->\n" + text + "\n")
    return 0


def table_for(seed: int, repeats: list[int]) -> str:
    decode_and_process(repeated_capture(1, seed))  # warm-up: first calls pay for imports and caches
    rows = []
    for k in repeats:
        log = repeated_capture(k, seed)
        samples = len(decode_and_process.__globals__["decode_capture_log"](log).raw)
        cpu_s, answer = best_of(lambda: decode_and_process(log) if samples <= MAX_IMU_SAMPLES else _uncapped(log))
        rows.append((k, samples, len(log), cpu_s, answer))
    base = rows[0][3] / rows[0][1]
    lines = [
        f"simulate_throw({seed}), repeated back to back:",
        "",
        "| throws | IMU samples | capture log bytes | CPU s (decode + bounds + pipeline) | µs per sample | per-sample cost vs 1x | answer (past the cap: without it) |",
        "|---|---|---|---|---|---|---|",
    ]
    for k, n, size, cpu, answer in rows:
        lines.append(f"| {k} | {n:,} | {size:,} | {cpu:.3f} | {cpu / n * 1e6:.1f} | {cpu / n / base:.2f} | {answer} |")
    return "\n".join(lines)


def _uncapped(log: bytes):  # noqa: ANN202 - past the cap: the pipeline alone, as before the cap
    from moladis.app.crud.throws import process_session
    import moladis.app.crud.throws as throws
    from moladis.frames import decode_capture_log

    import moladis.app.crud.bounds as bounds

    saved = bounds.MAX_IMU_SAMPLES
    bounds.MAX_IMU_SAMPLES = 10**9
    try:
        return process_session(decode_capture_log(log))
    finally:
        bounds.MAX_IMU_SAMPLES = saved
    del throws


if __name__ == "__main__":
    raise SystemExit(main())

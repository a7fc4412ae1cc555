"""Device-side latency of a detected throw (issue 20 point 7):
`PYTHONPATH=bench python -m moladis_bench.bench_detection_latency [--devsim build/firmware/moladis-devsim]`.

The core's pipeline is timed on the host by `moladis-devsim --continuous --timing` (least of 3
runs per window) and scaled to the device by firmware/BENCH.md's QEMU count for one throw:
`moladis simulate --seed 2 --sensor lsm9ds1_16g`, 2856 samples, pipeline_insn 121,319,480.
That throw is timed right before each window, as a forward button capture (--timing-ref:
host_ref_ms), so device_insn(window) ~= host_ms(window) / host_ref_ms x 121.3 M, the two
measured under the same load. At 64 MHz and about one
instruction a cycle (the M4F's flash wait states and FPU stalls make it a floor, not a ceiling),
seconds = insn / 64e6. A ratio of host times, so the machine's load matters less than the
absolute times do; the lead re-runs it quietly."""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

QEMU_PIPELINE_INSN = 121_319_480  # firmware/BENCH.md, seed 2, lsm9ds1_16g
CPU_HZ = 64e6
CUT_DELAY_S = 0.4 + 0.1  # the window closes 0.4 s into the still and is known 0.1 s later


def _devsim(devsim: str, csv: Path, ref: Path) -> list[dict]:
    out = subprocess.run([devsim, "--continuous", str(csv), "--timing-ref", str(ref)], check=True,
                         capture_output=True, text=True).stdout
    return [json.loads(x) for x in out.splitlines()]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="bench_detection_latency", description=__doc__)
    p.add_argument("--devsim", default="build/firmware/moladis-devsim")
    p.add_argument("--seeds", default="0,1")
    p.add_argument("--minutes", type=float, default=10.0)
    args = p.parse_args(argv)
    from moladis.kinematics import simulate_throw, write_capture_csv
    from moladis_bench.sessions.blind import generate_session as blind
    from moladis_bench.sessions.own import generate_session as own

    with tempfile.TemporaryDirectory() as d:
        ref_csv = Path(d) / "seed2.csv"
        write_capture_csv(ref_csv, simulate_throw(2, "lsm9ds1_16g")[0])
        refs = []
        rows = []
        detect_ns = []
        for seed in map(int, args.seeds.split(",")):
            for gen, make in (("own", lambda s: own(s, args.minutes, throws=max(3, int(args.minutes / 2)))),
                              ("blind", lambda s: blind(seed=s, minutes=args.minutes))):
                csv, _ = make(seed).write(d, f"{gen}{seed}")
                lines = _devsim(args.devsim, csv, ref_csv)
                for x in lines[:-1]:
                    refs.append(x["host_ref_ms"])
                    rows.append(dict(gen=gen, seed=seed, samples=x["samples"], reversed=x["reversed"],
                                     clipped="accel_clipped" in x["flags"], ms=x["host_pipeline_ms"],
                                     insn=x["host_pipeline_ms"] / x["host_ref_ms"] * QEMU_PIPELINE_INSN))
                detect_ns.append((lines[-1]["host_detect_ns_per_sample"], statistics.median(refs[-len(lines) + 1:])))
    insn_per_ms = QEMU_PIPELINE_INSN / statistics.median(refs)
    print(f"reference: seed 2 button capture timed before each window, host {statistics.median(refs):.3f} ms "
          f"median ({min(refs):.3f}-{max(refs):.3f}) = {QEMU_PIPELINE_INSN:,} insn\n")
    print("| windows | kind | samples median | host ms median (max) | device M insn median (max) "
          "| device s at 64 MHz median (max) | closing still -> number computed, s (max) |")
    print("|---|---|---|---|---|---|---|")
    for label, sel in (("forward, clipped", lambda r: not r["reversed"] and r["clipped"]),
                       ("forward, not clipped", lambda r: not r["reversed"] and not r["clipped"]),
                       ("reversed, clipped", lambda r: r["reversed"] and r["clipped"]),
                       ("reversed, not clipped", lambda r: r["reversed"] and not r["clipped"]),
                       ("all", lambda r: True)):
        rs = [r for r in rows if sel(r)]
        if not rs:
            continue
        ms = [r["ms"] for r in rs]
        insn = [r["insn"] for r in rs]
        sec = [i / CPU_HZ for i in insn]
        print(f"| {len(rs)} | {label} | {statistics.median(r['samples'] for r in rs):.0f} "
              f"| {statistics.median(ms):.2f} ({max(ms):.2f}) | {statistics.median(insn) / 1e6:.1f} ({max(insn) / 1e6:.1f}) "
              f"| {statistics.median(sec):.2f} ({max(sec):.2f}) | {CUT_DELAY_S + max(sec):.2f} |")
    per_sample = statistics.median(ns / ref_ms * QEMU_PIPELINE_INSN / 1e6 for ns, ref_ms in detect_ns)
    del insn_per_ms
    print(f"\ndetector: host {statistics.median(ns for ns, _ in detect_ns):.0f} ns a sample (with two clock reads) ~ "
          f"{per_sample:.0f} insn a sample ~ {per_sample * 476 / CPU_HZ * 100:.1f} % of the CPU at 476 Hz")
    return 0


if __name__ == "__main__":
    sys.exit(main())

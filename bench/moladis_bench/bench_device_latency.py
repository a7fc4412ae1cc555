"""Continuous mode on the Cortex-M4F, counted under QEMU (issue 20 points 4 and 7):
`.venv/bin/python -m moladis_bench.bench_device_latency [--seeds 0,1] [--minutes 10]`
(after `bash firmware/cross/build.sh` and the host build of moladis-devsim; `make setup-bench`).

Each session (our generator and the blind one) is written as `session.bin` and replayed by the
bare-metal image `build/firmware-cross/moladis_continuous.elf` (firmware/cross/
baremetal_continuous.cpp) under `qemu-system-arm -M mps2-an386 -icount shift=0`: once through
ContinuousSampler::onReading alone, once through a Device in continuous mode whose session vault
is a RAM model of the NOR flash. Which figures are which:
- COUNTED (QEMU instructions): the per-sample cost; from the reading on which the detector cuts
  a window to the status that carries its number (copy out of the ring, pipeline, stream CRC) and
  to the summary's publish on `throws` (then the vault put with the window codec, publish); the held stream's encoding at MTU 247 and 23 and
  its notification count; the pipeline, CRC pass, codec and vault put/load alone.
- COMPUTED: seconds = instructions / 64 MHz at 1.0 cycle an instruction (a floor: flash wait
  states and FPU stalls) and at 1.3; the flash's own time from the operations the vault asked
  for, at the nRF52840 datasheet's maxima (page erase 85 ms, word write 41 us), since QEMU's
  RAM has none; the radio's time from the notification count at a stated connection interval
  and packets per connection event (1M PHY air time caps the packets an event can carry).
- The detector's own delay before the cut (close_n + the still flag's lookahead, 0.4 + 0.1 s,
  server/moladis/detect/settings.py) is added for "from the first sample of the closing still".
Where the pipeline's instructions go: each kept window, as the device's pipeline runs it, is
written by the image to `windows.bin`, and `build/firmware-cross/moladis_pipeline.elf`
(firmware/cross/baremetal_pipeline.cpp: the pipeline compiled again with the stage scopes of
moladis/core/pipeline/profile.h) counts its stages on the same windows (COUNTED, exclusive of
nested stages; its peak must equal the device's).
A cross-check: every throw the device keeps under QEMU is one `moladis-devsim --continuous`
prints for the same CSV (same sample count, peak within 1 cm/s), so the image ran the core on
the same readings the host build does."""

from __future__ import annotations

import argparse
import csv
import json
import math
import shutil
import statistics
import struct
import subprocess
import sys
import tempfile
from pathlib import Path

CPU_HZ = 64e6
CPI = (1.0, 1.3)
ODR_HZ = 476.0
ERASE_PAGE_S = 85e-3       # nRF52840 PS, NVMC t_ERASEPAGE (max)
WRITE_WORD_S = 41e-6       # nRF52840 PS, NVMC t_WRITE, one 32-bit word (max)
CUT_DELAY_S = 0.4 + 0.1    # close_n + still_before_n (settings.py): the cut comes this late
TARGET_S = 3.0
ERASE_AHEAD_PAGES = 5      # a vault region (20 KB), erased ahead 100 ms after each summary
# Kept in step with firmware/lib/core/src/sensor.cpp kLsm9ds1_16g (SPEC 4.1 scales).
ACCEL_G_PER_COUNT = 732000 * 1e-9
GYRO_DPS_PER_COUNT = 70000 * 1e-6
MAG_UT_PER_COUNT = 14000 * 1e-6
# BLE 1M PHY: an LL data PDU of n payload bytes is (1 + 4 + 2 + n + 3) bytes at 1 us a bit,
# then T_IFS, the peer's empty PDU (80 us) and T_IFS before the next one.
T_IFS_S = 150e-6
EMPTY_PDU_S = 80e-6


def _llround(x: float) -> int:
    """C's llround for x >= 0 (half away from zero), exact."""
    i = math.floor(x)
    return i + (1 if x - i >= 0.5 else 0)


def _saturate(counts: float) -> int:
    r = round(counts)  # nearbyint: half to even, as Python's round
    return max(-32768, min(32767, r))


def write_session_bin(csv_path: Path, out: Path) -> int:
    """The CSV as moladis-devsim reads it (tools/capture_csv.cpp), one 22-byte record a reading."""
    with csv_path.open(newline="") as f:
        rows = csv.reader(f)
        header = [h.strip() for h in next(rows)]
        if header[:7] != ["time_s", "ax_g", "ay_g", "az_g", "gx_dps", "gy_dps", "gz_dps"]:
            raise ValueError(f"{csv_path}: expected time_s,ax_g,...,gz_dps first, got {header[:7]}")
        has_mag = header[7:10] == ["mx_uT", "my_uT", "mz_uT"]
        records = []
        t0 = None
        for row in rows:
            v = [float(x) for x in row]
            t0 = v[0] if t0 is None else t0
            acc = [_saturate(v[1 + a] / ACCEL_G_PER_COUNT) for a in range(3)]
            gyr = [_saturate(v[4 + a] / GYRO_DPS_PER_COUNT) for a in range(3)]
            mag = [_saturate(v[7 + a] / MAG_UT_PER_COUNT) for a in range(3)] if has_mag else [0, 0, 0]
            records.append(struct.pack("<I9h", _llround((v[0] - t0) * 1e6), *acc, *gyr, *mag))
    out.write_bytes(b"MLSS" + struct.pack("<IB3x", len(records), int(has_mag)) + b"".join(records))
    return len(records)


def run_qemu(qemu: str, elf: Path, workdir: Path) -> tuple[list[dict], int]:
    proc = subprocess.run([qemu, "-M", "mps2-an386", "-nographic", "-monitor", "none", "-serial", "none",
                           "-semihosting-config", "enable=on,target=native",
                           "-icount", "shift=0,align=off,sleep=off", "-kernel", str(elf)],
                          cwd=workdir, capture_output=True, text=True, timeout=3600)
    # Semihosting's console goes to stderr when stdout is not a terminal: both are read.
    lines = [json.loads(x) for x in (proc.stdout + proc.stderr).splitlines() if x.startswith("{")]
    return lines, proc.returncode


def packet_s(payload_bytes: int) -> float:
    return (10 + payload_bytes) * 8e-6 + T_IFS_S + EMPTY_PDU_S + T_IFS_S


def link_s(notifications: int, value_bytes: int, ci_s: float, per_event: int, ll_payload: int) -> float:
    """Radio time for `notifications` values of about value_bytes each: L2CAP (4) + ATT (3)
    headers, cut into LL PDUs of ll_payload bytes, at most per_event PDUs an event (and what
    1M PHY air time lets through in ci_s)."""
    pdus_each = math.ceil((value_bytes + 7) / ll_payload)
    fit = max(1, int(ci_s / packet_s(ll_payload)))
    events = math.ceil(notifications * pdus_each / min(per_event, fit))
    return events * ci_s


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="bench_device_latency", description=__doc__.split("\n\n")[0])
    p.add_argument("--seeds", default="0,1")
    p.add_argument("--minutes", type=float, default=10.0)
    p.add_argument("--qemu", default="qemu-system-arm")
    p.add_argument("--elf", default="build/firmware-cross/moladis_continuous.elf")
    p.add_argument("--devsim", default="build/firmware/moladis-devsim")
    p.add_argument("--profile-elf", default="build/firmware-cross/moladis_pipeline.elf")
    p.add_argument("--keep-windows", default=None,
                   help="copy each session's windows.bin here (to re-run moladis_pipeline.elf alone)")
    p.add_argument("--windows", default=None,
                   help="only count the pipeline's stages on DIR/*.bin (windows kept by an earlier run's "
                        "--keep-windows), with --profile-elf and, if given, --before-elf side by side")
    p.add_argument("--before-elf", default=None, help="a moladis_pipeline.elf of an earlier commit (with --windows)")
    p.add_argument("--before-cut-to-summary-insn", type=int, default=None,
                   help="with --windows: the worst window's counted cut -> summary of a full run at --before-elf's "
                        "commit, to compute it now (only the pipeline changed)")
    p.add_argument("--flash-s", type=float, default=0.0, help="that window's flash time (s) in the same run")
    args = p.parse_args(argv)
    if args.windows:
        return _stages_only(args)
    from moladis_bench.sessions.blind import generate_session as blind
    from moladis_bench.sessions.own import generate_session as own

    elf = Path(args.elf).resolve()
    profile_elf = Path(args.profile_elf).resolve()
    for image in (elf, profile_elf):
        if not image.exists():
            print(f"expected {image}: bash firmware/cross/build.sh", file=sys.stderr)
            return 2
    stage_names: list[str] = []
    sampler, sampling, kept, gated, sizes, stacks = [], [], [], [], [], []
    with tempfile.TemporaryDirectory() as d:
        for seed in map(int, args.seeds.split(",")):
            for gen, make in (("own", lambda s: own(s, args.minutes, throws=max(3, int(args.minutes / 2)))),
                              ("blind", lambda s: blind(seed=s, minutes=args.minutes))):
                work = Path(d) / f"{gen}{seed}"
                work.mkdir()
                csv_path, _ = make(seed).write(work, "session")
                write_session_bin(csv_path, work / "session.bin")
                lines, rc = run_qemu(args.qemu, elf, work)
                if rc != 0 or not lines:
                    print(f"{gen} seed {seed}: the QEMU image exited {rc} after {len(lines)} lines: {lines[-1:]}",
                          file=sys.stderr)
                    return 1
                host = [json.loads(x) for x in subprocess.run(
                    [args.devsim, "--continuous", str(csv_path)], check=True, capture_output=True,
                    text=True).stdout.splitlines()]
                dev = [x for x in lines if x.get("pass") == "device" and x["kept"]]
                if len(dev) != len(host) or any(
                        a["samples"] != b["samples"] or abs(a["peak_speed_cmps"] - b["peak_speed_mps"] * 100) > 1
                        for a, b in zip(dev, host)):
                    print(f"{gen} seed {seed}: QEMU kept {[(a['samples'], a['peak_speed_cmps']) for a in dev]}, "
                          f"devsim {[(b['samples'], round(b['peak_speed_mps'] * 100)) for b in host]}",
                          file=sys.stderr)
                    return 1
                for a, b in zip(dev, host):
                    a.update(gen=gen, seed=seed, clipped="accel_clipped" in b["flags"])
                    # The number's status: found, with this throw's peak, and no flash operation before it.
                    if (a["cut_to_number_insn"] == 0 or a["number_peak_cmps"] != a["peak_speed_cmps"]
                            or a["flash_ops_cut_to_number"] != 0):
                        print(f"{gen} seed {seed} window {a['window']}: expected a processing status with the "
                              f"peak {a['peak_speed_cmps']} cm/s before any flash operation, got "
                              f"{a['cut_to_number_insn']} insn, peak {a['number_peak_cmps']}, "
                              f"{a['flash_ops_cut_to_number']} flash operations", file=sys.stderr)
                        return 1
                if args.keep_windows:
                    Path(args.keep_windows).mkdir(parents=True, exist_ok=True)
                    shutil.copy(work / "windows.bin", Path(args.keep_windows) / f"{gen}{seed}.bin")
                plines, prc = run_qemu(args.qemu, profile_elf, work)
                prof = [x for x in plines if x.get("pass") == "profile"]
                stage_names = next((x["names"] for x in plines if x.get("pass") == "profile_stages"), stage_names)
                if prc != 0 or [x["window"] for x in prof] != [a["window"] for a in dev] or any(
                        x["peak_speed_cmps"] != a["peak_speed_cmps"] for x, a in zip(prof, dev)):
                    print(f"{gen} seed {seed}: the profiling image (exit {prc}) gave windows/peaks "
                          f"{[(x['window'], x['peak_speed_cmps']) for x in prof]}, the device "
                          f"{[(a['window'], a['peak_speed_cmps']) for a in dev]}: {plines[-1:]}", file=sys.stderr)
                    return 1
                for x, a in zip(prof, dev):
                    a.update(stage_insn=x["stage_insn"], stage_calls=x["stage_calls"], profiled_insn=x["total_insn"])
                kept += dev
                gated += [x for x in lines if x.get("pass") == "device" and not x["kept"]]
                sampler += [x for x in lines if x.get("pass") == "sampler"]
                sampling += [x for x in lines if x.get("pass") == "device_sampling"]
                sizes += [x for x in lines if x.get("pass") == "sizes"]
                stacks += [dict(x, session=f"{gen}{seed}") for x in lines if x.get("pass") == "stack"]
    _report(args, sampler, sampling, kept, gated)
    _report_stages(stage_names, kept)
    _report_highg(sizes[0])
    return _report_stack(stacks)


def _report_stack(stacks: list[dict]) -> int:
    """The deepest the core's stack went in each session (QEMU paints it at start-up), against
    the stack the image has: the mbed main thread's 32 KB on the wristband (nrf52840.ld)."""
    print("\n## Stack (deepest, both passes: the sampler, then a Device cutting, processing and storing)\n")
    print("| session | deepest stack B | stack B |")
    print("|---|---:|---:|")
    for x in stacks:
        print(f"| {x['session']} | {x['stack_max_bytes']:,} | {x['stack_bytes']:,} |")
    overflowed = [x["session"] for x in stacks if x["stack_max_bytes"] >= x["stack_bytes"]]
    if overflowed:
        print(f"the stack overflowed in {overflowed}", file=sys.stderr)
        return 1
    return 0


def _profile_windows(qemu: str, image: Path, files: list[Path]) -> tuple[list[str], list[dict]]:
    names: list[str] = []
    rows: list[dict] = []
    with tempfile.TemporaryDirectory() as d:
        for f in files:
            shutil.copy(f, Path(d) / "windows.bin")
            lines, rc = run_qemu(qemu, image, Path(d))
            if rc != 0:
                raise SystemExit(f"{image} on {f}: exit {rc}, {lines[-1:]}")
            names = next((x["names"] for x in lines if x.get("pass") == "profile_stages"), names)
            rows += [dict(x, session=f.stem) for x in lines if x.get("pass") == "profile"]
    return names, rows


def _stages_only(args) -> int:
    """The pipeline's stages on kept windows, now and (--before-elf) at an earlier commit."""
    files = sorted(Path(args.windows).glob("*.bin"))
    if not files:
        print(f"expected windows (*.bin) in {args.windows}: run the bench with --keep-windows first", file=sys.stderr)
        return 2
    names, after = _profile_windows(args.qemu, Path(args.profile_elf).resolve(), files)
    before = _profile_windows(args.qemu, Path(args.before_elf).resolve(), files)[1] if args.before_elf else []
    if before and [(x["session"], x["window"], x["peak_speed_cmps"]) for x in before] != [
            (x["session"], x["window"], x["peak_speed_cmps"]) for x in after]:
        print("the two images disagree on a window's peak: "
              f"{[(x['session'], x['window'], x['peak_speed_cmps']) for x in before]} vs "
              f"{[(x['session'], x['window'], x['peak_speed_cmps']) for x in after]}", file=sys.stderr)
        return 1
    worst = max(range(len(after)), key=lambda i: (before or after)[i]["total_insn"])
    w = after[worst]
    print(f"Windows: {len(after)} kept windows of {', '.join(f.stem for f in files)} ({args.windows}); every peak "
          f"the same in both images. Worst: {w['session']} window {w['window']} ({w['samples']} samples).\n")
    print("| stage | before median | before max | after median | after max | worst window before | after |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for i, name in enumerate(names + ["**total**"]):
        def col(rows: list[dict]) -> list[int]:
            return [x["total_insn"] if i == len(names) else x["stage_insn"][i] for x in rows]
        a = col(after)
        b = col(before) if before else [0] * len(a)
        print(f"| {name} | {statistics.median(b):,.0f} | {max(b):,} | {statistics.median(a):,.0f} | {max(a):,} "
              f"| {b[worst]:,} | {a[worst]:,} |")
    if before and args.before_cut_to_summary_insn:
        # COMPUTED, not counted: the rest of cut -> summary (copy out of the ring, CRC, put) is
        # the same code on the same window; only the pipeline's count moves.
        now = args.before_cut_to_summary_insn - (before[worst]["total_insn"] - after[worst]["total_insn"])
        print(f"\nComputed for the worst window: cut -> summary {args.before_cut_to_summary_insn:,} - "
              f"({before[worst]['total_insn']:,} - {after[worst]['total_insn']:,}) = {now:,} insn; (a) still -> "
              f"summary on the phone = {CUT_DELAY_S} + CPU + {args.flash_s:.2f} s flash + 0.015 s (CI) = "
              + " / ".join(f"{CUT_DELAY_S + _s(now, cpi) + args.flash_s + 0.015:.2f} s" for cpi in CPI)
              + " at CPI " + " / ".join(f"{cpi:g}" for cpi in CPI) + ".")
    return 0


def _s(insn: float, cpi: float = 1.0) -> float:
    return insn * cpi / CPU_HZ


def _report(args, sampler: list[dict], sampling: list[dict], kept: list[dict], gated: list[dict]) -> None:
    n = sum(x["samples"] for x in sampler)
    per = sum(x["onreading_insn_per_sample"] * x["samples"] for x in sampler) / n
    worst = max(x["onreading_insn_max"] for x in sampler)
    det = sum(x["detector_push_insn_per_sample"] * x["samples"] for x in sampler) / n
    dev_per = sum(x["insn_per_sample"] * x["samples"] for x in sampling) / sum(x["samples"] for x in sampling)
    idle = statistics.median(x["idle_poll_insn"] for x in sampling)
    read = statistics.median(x["fake_read_insn_per_sample"] for x in sampler)
    print(f"Sessions: own and blind, seeds {args.seeds}, {args.minutes:g} min each; {n:,} samples; "
          f"{len(kept)} throws kept, {len(gated)} windows gated (swings); every kept throw equals "
          f"`moladis-devsim --continuous` (samples, peak within 1 cm/s).\n")
    print("## CPU per sample (counted), duty cycle at 476 Hz (computed)\n")
    print("| what | insn a sample (mean) | max | us at 64 MHz (CPI 1.0 / 1.3) | CPU at 476 Hz (CPI 1.0 / 1.3) |")
    print("|---|---:|---:|---:|---:|")
    for label, v, mx in (("ContinuousSampler::onReading (ring + StillBias + OrientationTracker + detector)", per,
                          f"{worst:,}"),
                         ("of which ThrowDetector::push alone (same readings, a second detector)", det, ""),
                         ("Device::poll in continuous mode, per reading (incl. the harness's fake IMU read, "
                          f"~{read:.0f} insn)", dev_per, "")):
        print(f"| {label} | {v:,.0f} | {mx} | {_s(v) * 1e6:.1f} / {_s(v, 1.3) * 1e6:.1f} "
              f"| {v * ODR_HZ / CPU_HZ * 100:.2f} % / {v * 1.3 * ODR_HZ / CPU_HZ * 100:.2f} % |")
    print(f"\nA poll with nothing to read: {idle:,.0f} insn (the sketch's loop adds BLE.poll and the IMU's "
          "I2C reads, not counted here).\n")

    print("## One kept throw: the parts (counted)\n")
    print("| part | insn median | max | ms at 64 MHz, max (CPI 1.0 / 1.3) |")
    print("|---|---:|---:|---:|")
    for label, key in (("pipeline on the detected window", "pipeline_insn"),
                       ("stream CRC pass (SessionEncoder::begin)", "crc_pass_insn"),
                       ("window codec: compress (windowEncode)", "encode_insn"),
                       ("window codec: decompress (windowDecode)", "decode_insn"),
                       ("SessionVault::put (codec + CRCs + programming calls; RAM flash)", "put_insn"),
                       ("SessionVault::load (read + CRCs + decode)", "load_insn"),
                       ("held stream sent at MTU 247 (encode + CRC, every notification)", "transfer_247_insn"),
                       ("held stream sent at MTU 23", "transfer_23_insn")):
        v = [x[key] for x in kept]
        print(f"| {label} | {statistics.median(v):,.0f} | {max(v):,} | {_s(max(v)) * 1e3:.1f} / "
              f"{_s(max(v), 1.3) * 1e3:.1f} |")
    coded = [x["coded_bytes"] / (x["samples"] * 20) * 100 for x in kept]
    print(f"\nCompressed size: median {statistics.median(coded):.1f} % of raw (max {max(coded):.1f} %); "
          f"every window decoded back bit for bit, and the vault's load returned the same samples.\n")

    print("## Latency: closing still -> the number on the phone (a0), -> summary on `throws` (a), "
          "-> held stream sent (b)\n")
    print("Per kept throw, counted: cut -> the status that carries the throw's number (state `processing`, "
          "`last_peak_speed_cmps`; it promises nothing held, captures_held does not count it yet) and "
          "cut -> the summary's publish (after the vault put: a summary is a held throw, SPEC 7.1). "
          "Flash time computed from the operations counted (pages erased x 85 ms + words programmed x "
          "41 us); no flash operation comes before the number (checked), and the put programs only "
          "(its region erased ahead, 100 ms after the previous summary). (a0) and (a) add up to one "
          "connection interval for the notification; 'from still' adds the detector's 0.5 s before the cut.\n")
    print("| windows | kind | samples median | cut -> number CPU s max (CPI 1.0 / 1.3) "
          "| cut -> summary CPU s max (CPI 1.0 / 1.3) | pages erased cut -> summary, max | flash s max "
          "| (a0) still -> number on the phone s max, CI 15 ms (CPI 1.0 / 1.3) "
          "| (a) still -> summary on the phone s max, CI 15 ms (CPI 1.0 / 1.3) |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|")

    def flash_s(x: dict) -> float:
        return x["pages_erased"] * ERASE_PAGE_S + x["bytes_programmed"] / 4 * WRITE_WORD_S

    def device_s(x: dict, cpi: float) -> float:
        return _s(x["cut_to_summary_insn"], cpi) + flash_s(x)

    def number_s(x: dict, cpi: float) -> float:
        return _s(x["cut_to_number_insn"], cpi)

    for label, sel in (("forward, clipped", lambda x: not x["reversed"] and x["clipped"]),
                       ("forward, not clipped", lambda x: not x["reversed"] and not x["clipped"]),
                       ("reversed, clipped", lambda x: x["reversed"] and x["clipped"]),
                       ("reversed, not clipped", lambda x: x["reversed"] and not x["clipped"]),
                       ("all", lambda x: True)):
        rs = [x for x in kept if sel(x)]
        if not rs:
            continue
        num = [x["cut_to_number_insn"] for x in rs]
        cpu = [x["cut_to_summary_insn"] for x in rs]
        print(f"| {len(rs)} | {label} | {statistics.median(x['samples'] for x in rs):.0f} "
              f"| {_s(max(num)):.2f} / {_s(max(num), 1.3):.2f} "
              f"| {_s(max(cpu)):.2f} / {_s(max(cpu), 1.3):.2f} | {max(x['pages_erased'] for x in rs)} "
              f"| {max(flash_s(x) for x in rs):.2f} "
              f"| {CUT_DELAY_S + max(number_s(x, 1.0) for x in rs) + 0.015:.2f} / "
              f"{CUT_DELAY_S + max(number_s(x, 1.3) for x in rs) + 0.015:.2f} "
              f"| {CUT_DELAY_S + max(device_s(x, 1.0) for x in rs) + 0.015:.2f} / "
              f"{CUT_DELAY_S + max(device_s(x, 1.3) for x in rs) + 0.015:.2f} |")
    worst_number = max(kept, key=lambda x: number_s(x, 1.3))
    a0_s = CUT_DELAY_S + number_s(worst_number, 1.3) + 0.015
    worst = max(kept, key=lambda x: device_s(x, 1.3))
    a_s = CUT_DELAY_S + device_s(worst, 1.3)
    print(f"\nWorst throw ({worst['gen']} seed {worst['seed']}, window {worst['window']}, {worst['samples']} samples, "
          f"{'reversed' if worst['reversed'] else 'forward'}): {worst['cut_to_number_insn']:,} insn cut -> number, "
          f"{worst['cut_to_summary_insn']:,} insn cut -> summary, "
          f"{worst['pages_erased']} pages erased, {worst['bytes_programmed']:,} B programmed.\n")

    erase_ahead_s = ERASE_AHEAD_PAGES * ERASE_PAGE_S
    print("(b) the held stream after the summary: the app writes start_transfer (one connection event "
          "each way: 2 CI), then the notifications go out; CPU of the transfer (counted) runs while the "
          "radio waits, so the stream takes max(CPU, radio), plus the erase ahead, which halts the CPU "
          f"100 ms after the summary, inside the transfer ({ERASE_AHEAD_PAGES} pages: {erase_ahead_s:.2f} s). "
          "Radio computed for the worst throw's stream "
          f"({worst['notifications_247']} notifications at MTU 247, {worst['notifications_23']} at MTU 23):\n")
    print("| MTU | LL payload | connection interval ms | packets an event | radio s | (b) still -> stream "
          "on the phone s (CPI 1.3) | <= 3 s |")
    print("|---:|---:|---:|---:|---:|---:|---|")
    for mtu, key, value in ((247, "notifications_247", 244), (23, "notifications_23", 20)):
        for ll in ((251, 27) if mtu == 247 else (27,)):
            for ci_ms in (7.5, 15.0, 30.0, 50.0):
                for ppe in (1, 2, 4, 6):
                    if (mtu == 23 or ll == 27) and ppe != 4:
                        continue
                    radio = link_s(worst[key], value, ci_ms / 1000, ppe, ll)
                    cpu = _s(worst[f"transfer_{mtu}_insn"], 1.3)
                    b_s = a_s + 0.015 + 2 * ci_ms / 1000 + max(cpu, radio) + erase_ahead_s
                    print(f"| {mtu} | {ll} | {ci_ms:g} | {ppe} | {radio:.2f} | {b_s:.2f} | "
                          f"{'yes' if b_s <= TARGET_S else 'no'} |")
    print(f"\n(a0) worst, from the first sample of the closing still to the throw's number on the phone "
          f"(status): {a0_s:.2f} s at CPI 1.3 and CI 15 ms "
          f"({CUT_DELAY_S + number_s(worst_number, 1.0) + 0.015:.2f} s at CPI 1.0). Target 3 s: "
          f"{'met' if a0_s <= TARGET_S else 'NOT met'}.")
    print(f"(a) worst, to the summary on `throws` (the throw held in flash): "
          f"{a_s + 0.015:.2f} s at CPI 1.3 and CI 15 ms ({CUT_DELAY_S + device_s(worst, 1.0) + 0.015:.2f} s at "
          f"CPI 1.0); from the cut itself {device_s(worst, 1.3) + 0.015:.2f} s. Within 3 s: "
          f"{'yes' if a_s + 0.015 <= TARGET_S else 'no'}.")


def _report_stages(names: list[str], kept: list[dict]) -> None:
    """The pipeline's stages on every kept window (moladis_pipeline.elf), and on the worst one."""
    worst = max(kept, key=lambda x: x["cut_to_summary_insn"])
    print("\n## The pipeline stage by stage (counted by moladis_pipeline.elf on the same windows)\n")
    print(f"Exclusive instruction counts (a stage nested in another is its own row). Worst throw: "
          f"{worst['gen']} seed {worst['seed']} window {worst['window']} ({worst['samples']} samples, "
          f"{'reversed' if worst['reversed'] else 'forward'}, {'clipped' if worst['clipped'] else 'not clipped'}).\n")
    print("| stage | insn median | max | worst throw | calls, worst throw |")
    print("|---|---:|---:|---:|---:|")
    for i, name in enumerate(names):
        v = [x["stage_insn"][i] for x in kept]
        print(f"| {name} | {statistics.median(v):,.0f} | {max(v):,} | {worst['stage_insn'][i]:,} "
              f"| {worst['stage_calls'][i]:,} |")
    prof = [x["profiled_insn"] for x in kept]
    plain = [x["pipeline_insn"] for x in kept]
    print(f"| **total, profiled image** | {statistics.median(prof):,.0f} | {max(prof):,} | "
          f"{worst['profiled_insn']:,} | |")
    print(f"| pipeline without the scopes (moladis_continuous.elf) | {statistics.median(plain):,.0f} | "
          f"{max(plain):,} | {worst['pipeline_insn']:,} | |")


def _report_highg(z: dict) -> None:
    """Issue 20's "add-on in continuous mode, or its RAM cost": the sizes the image printed."""
    window_s = z["ring_samples_needed"] / ODR_HZ
    need = math.ceil(window_s * z["highg_stored_hz"])
    per = z["highg_window_bytes"] / z["highg_window_samples"]
    spare = (z["ring_samples"] - z["ring_samples_needed"]) * z["packed_sample_bytes"]
    have = z["highg_window_bytes"] + spare
    print("\n## The high-g add-on in continuous mode: RAM it would need (sizes printed by the image)\n")
    print("| what | bytes |")
    print("|---|---:|")
    print(f"| add-on ring: the detector's longest window + look-ahead ({z['ring_samples_needed']} samples, "
          f"{window_s:.2f} s) at {z['highg_stored_hz']} Hz = {need} stored samples x {per:.2f} B | {need * per:,.0f} |")
    print(f"| idle in continuous mode: the ring slot's own HighGWindow ({z['highg_window_samples']} samples) "
          f"| {z['highg_window_bytes']:,} |")
    print(f"| idle in continuous mode: the sample ring's spare ({z['ring_samples']} held - {z['ring_samples_needed']} "
          f"needed) x {z['packed_sample_bytes']} B | {spare:,} |")
    print(f"| the work slot's HighGWindow (the copy of a window's add-on samples, as a button capture has) "
          f"| {z['highg_window_bytes']:,} (already reserved) |")
    print(f"\nNeeded {need * per:,.0f} B, idle {have:,} B: {'fits without new static RAM' if have >= need * per else 'does NOT fit'}"
          f" (sampler {z['sampler_bytes']:,} B and vault table {z['session_vault_bytes']} B already sit in the ring "
          "slot's trajectory array).")


if __name__ == "__main__":
    sys.exit(main())

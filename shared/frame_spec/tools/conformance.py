#!/usr/bin/env python3
"""Conformance runner (SPEC 10), run as tests/conformance/run.

Feeds every vector plus seeded mutations of them to each testee in one process per testee, and
requires every testee to print the same line for every input (and the vector's `expect_line` for
vectors). Then every session that decoded is re-encoded by each testee's `--encode`, which must give
the same bytes (a round-trip vector's own). Prints the first few disagreements and one closing line
`N passed, N failed`.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import struct
import subprocess
import sys
import tempfile
import threading
import zlib
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[3]
VECTORS_DIR = REPO / "shared" / "frame_spec" / "vectors"
CONFORMANCE_DIR = REPO / "tests" / "conformance"
TESTEES = ("py", "ts", "cpp")
KINDS = ("log", "legacy", "status", "command", "verify", "throw_summary")
MAX_SHOWN = 5


@dataclass
class Case:
    label: str  # vector name or mutation description
    line: str  # the testee input line
    expect: str | None = None  # required answer (vectors only)
    roundtrip: bool = False


# ------------------------------------------------------------------ inputs


def load_vectors() -> list[Case]:
    index = json.loads((VECTORS_DIR / "index.json").read_text())
    cases = []
    for name in index["vectors"]:
        path = VECTORS_DIR / f"{name}.json"
        if not path.exists():
            raise SystemExit(f"vector file missing: {path}")
        v = json.loads(path.read_text())
        cases.append(Case(name, f"{v['kind']}:{v['hex']}", v["expect_line"], v["roundtrip"]))
    return cases


def records(log: bytes) -> list[bytes] | None:
    """Notification values of a well-framed log, or None."""
    out, o = [], 0
    while o < len(log):
        if len(log) - o < 2:
            return None
        n = log[o] | log[o + 1] << 8
        if o + 2 + n > len(log):
            return None
        out.append(log[o + 2:o + 2 + n])
        o += 2 + n
    return out


def join(recs: list[bytes]) -> bytes:
    return b"".join(struct.pack("<H", len(r)) + r for r in recs)


def stream_of(log: bytes) -> bytes | None:
    """The session stream of a well-framed log with records in seq order (any chunking)."""
    recs = records(log)
    if not recs or any(len(r) < 2 for r in recs):
        return None
    recs = sorted(recs, key=lambda r: r[0] | r[1] << 8)
    return b"".join(r[2:] for r in recs)


def chunk(stream: bytes, size: int) -> bytes:
    return join([struct.pack("<H", k) + stream[i:i + size] for k, i in enumerate(range(0, len(stream), size))])


def fix_crc(stream: bytes) -> bytes:
    """Recompute the SessionEnd CRC if the stream ends with something shaped like one."""
    if len(stream) >= 15 and stream[-15] == 0x04 and stream[-14:-12] == b"\x0c\x00":
        return stream[:-4] + struct.pack("<I", zlib.crc32(stream[:-4]) & 0xFFFFFFFF)
    return stream


class Mutator:
    """Seeded mutations of the vectors; each returns (label, kind, bytes)."""

    def __init__(self, vectors: list[Case], seed: int) -> None:
        self.rng = random.Random(seed)
        self.seeds: list[tuple[str, str, bytes]] = []
        for case in vectors:
            kind, _, hexed = case.line.partition(":")
            self.seeds.append((case.label, kind, bytes.fromhex(hexed)))
        self.logs = [s for s in self.seeds if s[1] == "log" and s[2]]
        self.valid_logs = [s for s in self.logs if '"ok":true' in next(
            c.expect for c in vectors if c.label == s[0])]
        self.ops = [
            (self.bit_flip, 3), (self.truncate, 2), (self.splice, 1), (self.reorder, 2),
            (self.duplicate_record, 1), (self.drop_record, 1), (self.random_kind, 1), (self.random_bytes, 1),
            (self.stream_byte, 2), (self.frame_field, 2), (self.rechunk, 1), (self.record_header, 1), (self.bad_hex, 0.1),
        ]
        self.weights = [w for _, w in self.ops]

    def pick(self, pool=None) -> tuple[str, str, bytes]:
        return self.rng.choice(pool or self.seeds)

    def make(self) -> Case:
        op = self.rng.choices([f for f, _ in self.ops], self.weights)[0]
        label, kind, data = op()
        if isinstance(data, str):  # raw line (bad_hex)
            return Case(label, data)
        return Case(label, f"{kind}:{data.hex()}")

    def bit_flip(self):
        name, kind, data = self.pick()
        if not data:
            return f"bit_flip({name})", kind, b"\x01"
        b = bytearray(data)
        flips = self.rng.randint(1, 3)
        for _ in range(flips):
            i = self.rng.randrange(len(b))
            b[i] ^= 1 << self.rng.randrange(8)
        return f"bit_flip({name}, {flips})", kind, bytes(b)

    def truncate(self):
        name, kind, data = self.pick()
        n = self.rng.randrange(len(data) + 1) if data else 0
        return f"truncate({name}, {n})", kind, data[:n]

    def splice(self):
        (a, _, da), (b, _, db) = self.pick(self.logs), self.pick(self.logs)
        ra, rb = records(da), records(db)
        if ra and rb and self.rng.random() < 0.5:
            i, j = self.rng.randrange(len(ra) + 1), self.rng.randrange(len(rb) + 1)
            return f"splice_records({a}, {b})", "log", join(ra[:i] + rb[j:])
        i, j = self.rng.randrange(len(da) + 1), self.rng.randrange(len(db) + 1)
        return f"splice_bytes({a}, {b})", "log", da[:i] + db[j:]

    def reorder(self):
        name, _, data = self.pick(self.valid_logs)
        recs = records(data)
        self.rng.shuffle(recs)
        return f"reorder({name})", "log", join(recs)

    def duplicate_record(self):
        name, _, data = self.pick(self.logs)
        recs = records(data) or [data]
        k = self.rng.randrange(len(recs))
        recs.insert(self.rng.randrange(len(recs) + 1), recs[k])
        return f"duplicate_record({name}, {k})", "log", join(recs)

    def drop_record(self):
        name, _, data = self.pick(self.logs)
        recs = records(data) or [data]
        k = self.rng.randrange(len(recs))
        del recs[k]
        return f"drop_record({name}, {k})", "log", join(recs)

    def random_kind(self):
        name, kind, data = self.pick()
        other = self.rng.choice([k for k in KINDS if k != kind])
        return f"as_{other}({name})", other, data

    def random_bytes(self):
        kind = self.rng.choice(KINDS)
        n = self.rng.choice((0, 1, 2, 3, 7, 9, 14, 20, 22, self.rng.randrange(400)))
        return f"random_bytes({n})", kind, bytes(self.rng.randrange(256) for _ in range(n))

    def stream_byte(self):
        """Change stream bytes below the CRC (the CRC recomputed) to reach the frame checks."""
        name, _, data = self.pick(self.valid_logs)
        stream = bytearray(stream_of(data))
        for _ in range(self.rng.randint(1, 2)):
            i = self.rng.randrange(len(stream) - 4)
            stream[i] = self.rng.choice((0, 1, 2, 3, 4, 5, 0xFF, 0x7F, 0x80, stream[i] ^ 1, self.rng.randrange(256)))
        size = self.rng.choice((18, 242, self.rng.randint(1, 242)))
        return f"stream_byte({name})", "log", chunk(fix_crc(bytes(stream)), size)

    def frame_field(self):
        """Rewrite a frame's type, len, first_index or count, or a header byte, under a fixed CRC."""
        name, _, data = self.pick(self.valid_logs)
        stream = bytearray(stream_of(data))
        starts, p = [], 0
        while p + 3 <= len(stream):
            starts.append(p)
            p += 3 + (stream[p + 1] | stream[p + 2] << 8)
        at = self.rng.choice(starts)
        offset = self.rng.choice((0, 1, 2, 3, 4, 5, 6, 7) if at else (0, 1, 2, *range(3, 141)))
        value = self.rng.choice((0, 1, 2, 3, 4, 5, 0xFF, 0x7F, 0x80, stream[at + offset] + 1 & 0xFF,
                                 stream[at + offset] - 1 & 0xFF, self.rng.randrange(256)))
        stream[at + offset] = value
        size = self.rng.choice((18, 242, self.rng.randint(1, 242)))
        return f"frame_field({name}, {at}+{offset}={value})", "log", chunk(fix_crc(bytes(stream)), size)

    def rechunk(self):
        name, _, data = self.pick(self.valid_logs)
        stream = stream_of(data)
        size = self.rng.randint(1, 242)
        out = records(chunk(stream, size))
        if self.rng.random() < 0.5:
            self.rng.shuffle(out)
        return f"rechunk({name}, {size})", "log", join(out)

    def record_header(self):
        """Rewrite one record's length or seq."""
        name, _, data = self.pick(self.logs)
        recs = records(data)
        if not recs:
            return f"record_header({name})", "log", data
        k = self.rng.randrange(len(recs))
        b = bytearray(join(recs))
        o = sum(2 + len(r) for r in recs[:k])
        field = self.rng.randrange(4)
        b[o + field] = self.rng.choice((0, 1, 2, 3, 0xF4, 0xF5, 0xFF, b[o + field] ^ 1))
        return f"record_header({name}, {k}, {field})", "log", bytes(b)

    def bad_hex(self):
        name, kind, data = self.pick()
        text = f"{kind}:{data.hex()}"
        choice = self.rng.randrange(5)
        if choice == 0:
            text = text + "0"
        elif choice == 1:
            text = text.upper()
        elif choice == 2:
            text = text.replace(":", ": ", 1)
        elif choice == 3:
            text = f"{kind}:{data.hex().upper()}"  # upper-case digits are valid hex
        else:
            text = "unknown:" + data.hex()
        return f"hex_form({name}, {choice})", kind, text


# ------------------------------------------------------------------ running


def run_testee(path: Path, lines: list[str], extra: list[str], timeout_s: float) -> tuple[list[str], str]:
    """All lines through one process; returns its output lines and a problem note ('' if none).

    A writer thread feeds stdin while this thread drains stdout, so neither pipe can fill up and
    stall the other; a timer kills a testee that hangs.
    """
    payload = ("\n".join(lines) + "\n").encode("ascii")
    with tempfile.TemporaryFile() as err:
        proc = subprocess.Popen([str(path), *extra], stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=err)

        def feed() -> None:
            try:
                proc.stdin.write(payload)
            except (BrokenPipeError, ValueError):
                pass
            finally:
                try:
                    proc.stdin.close()
                except BrokenPipeError:
                    pass

        timed_out = threading.Event()

        def kill() -> None:
            timed_out.set()
            proc.kill()

        writer = threading.Thread(target=feed, daemon=True)
        timer = threading.Timer(timeout_s, kill)
        writer.start()
        timer.start()
        out = proc.stdout.read()
        proc.wait()
        timer.cancel()
        writer.join(5)
        note = f"timed out after {timeout_s:.0f} s" if timed_out.is_set() else (
            "" if proc.returncode == 0 else f"exit status {proc.returncode}")
        err.seek(0)
        stderr = err.read().decode("utf-8", "replace").strip()
    if stderr:
        note = (note + "; " if note else "") + "stderr: " + stderr[-500:]
    got = out.decode("utf-8", "replace").split("\n")
    if got and got[-1] == "":
        got.pop()
    if len(got) != len(lines):
        note = (note + "; " if note else "") + f"{len(got)} output lines for {len(lines)} inputs"
    return got, note


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="tests/conformance/run", description=__doc__.splitlines()[0])
    parser.add_argument("--only", default=",".join(TESTEES),
                        help="comma-separated testees to require (default: py,ts,cpp)")
    parser.add_argument("--mutations", type=int, default=10_000)
    parser.add_argument("--seed", type=int, default=20261213)
    parser.add_argument("--timeout", type=float, default=900.0, help="seconds per testee")
    parser.add_argument("--no-encode", action="store_true",
                        help="skip re-encoding the decoded sessions through each testee's --encode")
    parser.add_argument("--show", type=int, default=MAX_SHOWN, help="disagreements to print")
    parser.add_argument("--testee", action="append", default=[], metavar="NAME=PATH",
                        help="run PATH in place of tests/conformance/testee-NAME (to test the runner itself)")
    args = parser.parse_args(argv)

    wanted = [t.strip() for t in args.only.split(",") if t.strip()]
    unknown = [t for t in wanted if t not in TESTEES]
    if unknown or not wanted:
        parser.error(f"--only: need names from {','.join(TESTEES)}, got {args.only!r}")
    testees = {t: CONFORMANCE_DIR / f"testee-{t}" for t in wanted}
    for override in args.testee:
        name, sep, path = override.partition("=")
        if not sep or name not in testees:
            parser.error(f"--testee: need NAME=PATH with NAME in --only, got {override!r}")
        testees[name] = Path(path)
    missing = [str(p) for p in testees.values() if not (p.is_file() and os.access(p, os.X_OK))]
    if missing:
        print(f"missing testee(s): {', '.join(missing)} (build them with `make setup`, or pass --only)")
        print("0 passed, 1 failed")
        return 1

    vectors = load_vectors()
    mutator = Mutator(vectors, args.seed)
    cases = vectors + [mutator.make() for _ in range(args.mutations)]
    lines = [c.line for c in cases]

    outputs = run_all(testees, lines, [], args.timeout)
    passed, failed, shown = judge(cases, outputs, args.show)

    # Encoders: every session some input decoded to, re-encoded by each codec's `--encode`, must
    # give the same bytes (and a round-trip vector's own bytes).
    roundtrip = {c.label: c.line.partition(":")[2] for c in cases[:len(vectors)] if c.roundtrip}
    encode_cases = []
    if not args.no_encode:
        reference = outputs[next(iter(testees))]
        for i, case in enumerate(cases):
            answer = reference[i] if i < len(reference) else ""
            if case.line.startswith("log:") and answer.startswith('{"ok":true,"session":{"end"') and \
                    all(i < len(outputs[t]) and outputs[t][i] == answer for t in testees):
                session = json.loads(answer)["session"]
                request = json.dumps({"chunk_bytes": session["transport"]["chunk_bytes"], "session": session},
                                     sort_keys=True, separators=(",", ":"))
                encode_cases.append(Case(f"encode({case.label})", "encode:" + request, roundtrip.get(case.label)))
        encoded = run_all(testees, [c.line.partition(":")[2] for c in encode_cases], ["--encode"], args.timeout)
        p2, f2, _ = judge(encode_cases, encoded, args.show - shown)
        passed, failed = passed + p2, failed + f2
    print(f"{passed} passed, {failed} failed")
    return 1 if failed else 0


def run_all(testees: dict[str, Path], lines: list[str], extra: list[str], timeout_s: float) -> dict[str, list[str]]:
    """Every testee over the same lines, concurrently; problems are printed."""
    outputs: dict[str, list[str]] = {}
    notes: dict[str, str] = {}

    def work(name: str, path: Path) -> None:
        outputs[name], notes[name] = run_testee(path, lines, extra, timeout_s)

    threads = [threading.Thread(target=work, args=item) for item in testees.items()]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for name in testees:
        if notes[name]:
            print(f"testee-{name}{' ' + ' '.join(extra) if extra else ''}: {notes[name]}")
    return outputs


def judge(cases: list[Case], outputs: dict[str, list[str]], show: int) -> tuple[int, int, int]:
    """(passed, failed, shown): a case passes when every testee gave one answer, the expected one."""
    passed = failed = shown = 0
    for i, case in enumerate(cases):
        answers = {name: (out[i] if i < len(out) else "<no output>") for name, out in outputs.items()}
        distinct = set(answers.values())
        if len(distinct) == 1 and (case.expect is None or case.expect in distinct):
            passed += 1
            continue
        failed += 1
        if shown < show:
            shown += 1
            kind, _, text = case.line.partition(":")
            print(f"--- #{i} {case.label} [{kind}] {text[:64]}{'...' if len(text) > 64 else ''} "
                  f"({len(text) // 2 if kind != 'encode' else len(text)} {'bytes' if kind != 'encode' else 'chars'})")
            if case.expect is not None:
                print(f"    expect: {case.expect[:240]}")
            for name, answer in answers.items():
                print(f"    {name:>6}: {answer[:240]}")
    return passed, failed, shown


if __name__ == "__main__":
    sys.exit(main())

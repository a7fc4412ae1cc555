"""Decoded values of the v1 frame spec, mirroring the canonical JSON of SPEC section 9."""

from __future__ import annotations

import operator
import struct
from collections.abc import MutableSequence
from dataclasses import dataclass, field
from typing import Any

# Generated from spec.json (shared/frame_spec/tools/gen_constants.py); re-exported for the codec.
from .spec_constants import COMMANDS, HIGHG_PARTS, MODES, RESULTS, SENSOR_MODELS, STATES, STATUS_HIGHG, STATUS_IMUS

__all__ = ["COMMANDS", "HIGHG_PARTS", "MODES", "RESULTS", "SENSOR_MODELS", "STATES", "STATUS_HIGHG", "STATUS_IMUS"]

SENSOR_MODEL_NAMES: dict[int, str] = {v: k for k, v in SENSOR_MODELS.items()}
# The high-g add-on's part (SPEC 4.5), only in a spec_version 2 header.
HIGHG_PART_NAMES: dict[int, str] = {v: k for k, v in HIGHG_PARTS.items()}
IDENTITY_PPM: tuple[int, ...] = (1000000, 0, 0, 0, 1000000, 0, 0, 0, 1000000)

RawSample = tuple[int, ...]  # dt_us, ax, ay, az, gx, gy, gz[, mx, my, mz]
TrajSample = tuple[int, int, int, int, int, int, int]  # x,y,z mm, vx,vy,vz mm/s, speed mm/s


def _ints(values: Any, n: int, name: str) -> tuple[int, ...]:
    out = tuple(int(v) for v in values)
    if len(out) != n:
        raise ValueError(f"{name}: need {n} values, got {len(out)}")
    return out


@dataclass
class Calibration:
    """Calibration in effect on the device (SPEC 4.1); identity by default."""

    id: int = 0
    accel_bias: tuple[int, int, int] = (0, 0, 0)
    accel_gain_ppm: tuple[int, int, int] = (0, 0, 0)
    gyro_bias: tuple[int, int, int] = (0, 0, 0)
    gyro_gain_ppm: tuple[int, int, int] = (0, 0, 0)
    mag_hard_iron: tuple[int, int, int] = (0, 0, 0)
    mag_soft_iron_ppm: tuple[int, ...] = (1000000, 0, 0, 0, 1000000, 0, 0, 0, 1000000)

    def to_canonical(self) -> dict:
        return {
            "accel_bias": list(self.accel_bias),
            "accel_gain_ppm": list(self.accel_gain_ppm),
            "gyro_bias": list(self.gyro_bias),
            "gyro_gain_ppm": list(self.gyro_gain_ppm),
            "id": self.id,
            "mag_hard_iron": list(self.mag_hard_iron),
            "mag_soft_iron_ppm": list(self.mag_soft_iron_ppm),
        }

    @classmethod
    def from_canonical(cls, d: dict) -> Calibration:
        return cls(
            id=int(d["id"]),
            accel_bias=_ints(d["accel_bias"], 3, "accel_bias"),
            accel_gain_ppm=_ints(d["accel_gain_ppm"], 3, "accel_gain_ppm"),
            gyro_bias=_ints(d["gyro_bias"], 3, "gyro_bias"),
            gyro_gain_ppm=_ints(d["gyro_gain_ppm"], 3, "gyro_gain_ppm"),
            mag_hard_iron=_ints(d["mag_hard_iron"], 3, "mag_hard_iron"),
            mag_soft_iron_ppm=_ints(d["mag_soft_iron_ppm"], 9, "mag_soft_iron_ppm"),
        )


@dataclass
class HighGHeader:
    """The second accelerometer named by a spec_version 2 header (SPEC 4.5)."""

    part: str = "ADXL375"
    per_frame: int = 240
    range_g: int = 200
    scale_ng: int = 49000000
    odr_mhz: int = 800000
    sample_count: int = 1
    # Row-major 3x3 rotation, 1e-6 units: v_imu = R @ v_highg (identity = axes parallel).
    rotation_ppm: tuple[int, ...] = IDENTITY_PPM

    def to_canonical(self) -> dict:
        return {
            "odr_mhz": self.odr_mhz, "part": self.part, "per_frame": self.per_frame,
            "range_g": self.range_g, "rotation_ppm": list(self.rotation_ppm),
            "sample_count": self.sample_count, "scale_ng": self.scale_ng,
        }

    @classmethod
    def from_canonical(cls, d: dict) -> HighGHeader:
        return cls(
            part=d["part"], per_frame=int(d["per_frame"]), range_g=int(d["range_g"]),
            scale_ng=int(d["scale_ng"]), odr_mhz=int(d["odr_mhz"]), sample_count=int(d["sample_count"]),
            rotation_ppm=_ints(d["rotation_ppm"], 9, "rotation_ppm"),
        )


@dataclass
class SessionHeader:
    """SessionHeader frame body (SPEC 4.1). `flags` bit 0 is `has_mag`; reserved is always 0."""

    sensor_model: str = "LSM9DS1"
    device_id: str = "000000000000"  # 12 lowercase hex digits, transmitted byte order
    firmware: str = "1.0.0"
    has_mag: bool = False
    capture_id: int = 1
    sample_count: int = 1
    odr_mhz: int = 476000
    accel_range_g: int = 16
    gyro_range_dps: int = 2000
    mag_range_uT: int = 0
    accel_scale_ng: int = 732000
    gyro_scale_udps: int = 70000
    mag_scale_pT: int = 0
    start_unix_ms: int = 0
    start_uptime_ms: int = 0
    raw_per_frame: int = 17
    traj_per_frame: int = 17
    traj_stride: int = 0
    calibration: Calibration = field(default_factory=Calibration)
    spec_version: int = 1
    highg: HighGHeader | None = None  # present exactly when spec_version is 2
    # flags bit 1 as decoded (SPEC 13); not in the canonical JSON, where `signature` says it.
    # The encoder sets the bit from the session's signature, not from here.
    signed: bool = field(default=False, compare=False)
    # flags bit 2 (SPEC 4.1): the samples are in measured (forward) time order, but the
    # reconstruction anchors at the still that closes the window and runs backwards. Canonical
    # JSON `end_anchored`, present only when set.
    end_anchored: bool = False

    @property
    def traj_count(self) -> int:
        """Trajectory samples this header promises: ceil(sample_count / traj_stride)."""
        if self.traj_stride == 0:
            return 0
        return -(-self.sample_count // self.traj_stride)

    def to_canonical(self) -> dict:
        return {
            "accel_range_g": self.accel_range_g,
            "accel_scale_ng": self.accel_scale_ng,
            "calibration": self.calibration.to_canonical(),
            "capture_id": self.capture_id,
            "device_id": self.device_id,
            "firmware": self.firmware,
            "gyro_range_dps": self.gyro_range_dps,
            "gyro_scale_udps": self.gyro_scale_udps,
            "has_mag": self.has_mag,
            "mag_range_uT": self.mag_range_uT,
            "mag_scale_pT": self.mag_scale_pT,
            "odr_mhz": self.odr_mhz,
            "raw_per_frame": self.raw_per_frame,
            "sample_count": self.sample_count,
            "sensor_model": self.sensor_model,
            "spec_version": self.spec_version,
            "start_unix_ms": self.start_unix_ms,
            "start_uptime_ms": self.start_uptime_ms,
            "traj_per_frame": self.traj_per_frame,
            "traj_stride": self.traj_stride,
        } | ({"highg": self.highg.to_canonical()} if self.highg is not None else {}) | (
            {"end_anchored": True} if self.end_anchored else {})

    @classmethod
    def from_canonical(cls, d: dict) -> SessionHeader:
        plain = {k: d[k] for k in (
            "sensor_model", "device_id", "firmware", "has_mag", "capture_id", "sample_count",
            "odr_mhz", "accel_range_g", "gyro_range_dps", "mag_range_uT", "accel_scale_ng",
            "gyro_scale_udps", "mag_scale_pT", "start_unix_ms", "start_uptime_ms",
            "raw_per_frame", "traj_per_frame", "traj_stride", "spec_version")}
        highg = HighGHeader.from_canonical(d["highg"]) if "highg" in d else None
        end_anchored = d.get("end_anchored", False)
        if not isinstance(end_anchored, bool):
            raise ValueError(f"header.end_anchored: need true or false, got {end_anchored!r}")
        return cls(calibration=Calibration.from_canonical(d["calibration"]), highg=highg,
                   end_anchored=end_anchored, **plain)


@dataclass
class SessionEnd:
    raw_count: int
    traj_count: int
    crc32: int

    def to_canonical(self) -> dict:
        return {"crc32": self.crc32, "raw_count": self.raw_count, "traj_count": self.traj_count}


@dataclass
class Transport:
    """How the stream travelled: chunk bytes per notification and how many notifications."""

    chunk_bytes: int = 242
    notifications: int = 0

    def to_canonical(self) -> dict:
        return {"chunk_bytes": self.chunk_bytes, "notifications": self.notifications}


@dataclass
class Signature:
    """The Signature frame of a signed capture (SPEC 13): which device key, and the HMAC-SHA256."""

    key_id: int
    hmac: bytes

    def to_canonical(self) -> dict:
        return {"hmac": self.hmac.hex(), "key_id": self.key_id}

    @classmethod
    def from_canonical(cls, d: dict) -> Signature:
        return cls(key_id=int(d["key_id"]), hmac=bytes.fromhex(d["hmac"]))


class RawRows(MutableSequence):
    """`Session.raw` as the decoder returns it: a list of RawSample tuples, unpacked from the
    samples' wire bytes only when something reads them. An upload never does (its counts come
    from the bytes, imu.raw_counts), and the 2,856 tuples of a 6 s capture cost ~1.5 ms, most of
    what was left of the decode. `len` needs no unpacking; any write marks the rows `edited`, so
    the wire bytes no longer speak for them (DecodedRaw.holds)."""

    def __init__(self, sample_bytes: bytes, row_format: struct.Struct) -> None:
        self._bytes, self._format = sample_bytes, row_format
        self._count = len(sample_bytes) // row_format.size
        self._rows: list[RawSample] | None = None
        self.edited = False

    def _list(self) -> list[RawSample]:
        if self._rows is None:
            self._rows = list(self._format.iter_unpack(self._bytes))
        return self._rows

    def __getstate__(self) -> dict:  # a struct.Struct does not pickle; its format does
        return self.__dict__ | {"_format": self._format.format}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state, _format=struct.Struct(state["_format"]))

    def __len__(self) -> int:
        return self._count if self._rows is None else len(self._rows)

    def __getitem__(self, index):  # noqa: ANN001, ANN204 - list's own overloads
        return self._list()[index]

    def __setitem__(self, index, value) -> None:  # noqa: ANN001
        self._list()[index] = value
        self.edited = True

    def __delitem__(self, index) -> None:  # noqa: ANN001
        del self._list()[index]
        self.edited = True

    def insert(self, index: int, value: RawSample) -> None:
        self._list().insert(index, value)
        self.edited = True

    def __iter__(self):  # noqa: ANN204
        return iter(self._list())

    def __eq__(self, other: object) -> bool:
        return self._list() == (other._list() if isinstance(other, RawRows) else other)

    __hash__ = None  # mutable, as a list

    def __repr__(self) -> str:
        return repr(self._list())


@dataclass(frozen=True)
class DecodedRaw:
    """The raw samples' wire bytes as the decoder read them, so the pipeline converts them to
    numbers in one step (imu.raw_counts) instead of from 2,856 tuples of Python ints. Valid only
    while `Session.raw` holds what was decoded (`holds`): an edited session falls back."""

    rows: RawRows  # the decoder's rows (identity, and that they were not edited, is checked)
    sample_bytes: bytes  # every RawSamples frame's samples, in order
    has_mag: bool
    # imu.raw_counts' array of these bytes, made once (read-only): an upload asks for it three
    # times (the bounds check, the pipeline's input, the stored blob).
    counts: list = field(default_factory=list, repr=False, compare=False)

    def holds(self, raw: list[RawSample]) -> bool:
        if raw is self.rows:
            return not raw.edited
        # Another list of the very tuples decoded (a copy). operator.is_ in C: a Python-level
        # comparison per sample cost ~0.3 ms per call.
        return not self.rows.edited and len(raw) == len(self.rows) and all(map(operator.is_, raw, self.rows))


@dataclass
class Session:
    """One decoded capture: header, raw int16 counts, device trajectory, end, transport."""

    header: SessionHeader
    raw: list[RawSample]  # a decoded session holds a RawRows: a list-like, unpacked when first read
    trajectory: list[TrajSample] = field(default_factory=list)
    end: SessionEnd | None = None
    transport: Transport = field(default_factory=Transport)
    # High-g add-on (spec_version 2): counts hx, hy, hz in its own axes, and per HighGSamples frame
    # the time of its first sample in microseconds after raw sample 0 (SPEC 4.5).
    highg: list[tuple[int, int, int]] = field(default_factory=list)
    highg_frame_t_us: list[int] = field(default_factory=list)
    # Signed captures (SPEC 13): the Signature frame, and (decoded sessions only) the stream bytes
    # its HMAC covers, so the server verifies exactly what arrived. Not part of the canonical JSON.
    signature: Signature | None = None
    signed_message: bytes | None = field(default=None, repr=False, compare=False)
    # Set by the decoder only (stream.decode_capture_log); a copy (dataclasses.replace) drops it.
    decoded_raw: DecodedRaw | None = field(default=None, init=False, repr=False, compare=False)

    def to_canonical(self) -> dict:
        if self.end is None:
            raise ValueError("a session without its SessionEnd has no canonical form")
        return {
            "end": self.end.to_canonical(),
            "header": self.header.to_canonical(),
            "raw": [list(map(int, s)) for s in self.raw],
            "trajectory": [list(map(int, s)) for s in self.trajectory],
            "transport": self.transport.to_canonical(),
        } | ({"highg": {"frame_t_us": list(self.highg_frame_t_us),
                        "samples": [list(map(int, s)) for s in self.highg]}}
             if self.header.highg is not None else {}) \
          | ({"signature": self.signature.to_canonical()} if self.signature is not None else {})

    @classmethod
    def from_canonical(cls, d: dict) -> Session:
        end = d.get("end")
        highg = d.get("highg") or {"frame_t_us": [], "samples": []}
        transport = d.get("transport") or {"chunk_bytes": 242, "notifications": 0}
        return cls(
            header=SessionHeader.from_canonical(d["header"]),
            raw=[tuple(int(v) for v in s) for s in d["raw"]],
            trajectory=[tuple(int(v) for v in s) for s in d.get("trajectory", [])],
            end=SessionEnd(int(end["raw_count"]), int(end["traj_count"]), int(end["crc32"])) if end else None,
            transport=Transport(int(transport["chunk_bytes"]), int(transport["notifications"])),
            highg=[_ints(s, 3, "highg sample") for s in highg["samples"]],
            highg_frame_t_us=[int(t) for t in highg["frame_t_us"]],
            signature=Signature.from_canonical(d["signature"]) if "signature" in d else None,
        )


LegacySample = tuple[int, int, int, int]  # x_cm, y_cm, z_cm, speed_cmps


@dataclass
class LegacySession:
    """A thesis-device capture: positions and speed in hundredths, as the device printed them."""

    samples: list[LegacySample]
    notifications: int = 0

    def to_canonical(self) -> dict:
        return {"legacy": [list(s) for s in self.samples], "transport": {"notifications": self.notifications}}

    @classmethod
    def from_canonical(cls, d: dict) -> LegacySession:
        return cls([tuple(int(v) for v in s) for s in d["legacy"]], int(d["transport"]["notifications"]))




@dataclass
class Status:
    """The `status` characteristic (SPEC 7): 14 bytes in version 1, 18 in version 2.

    Version 2 adds which IMU and which high-g add-on the device found at boot and its free heap
    after `BLE.begin()`; a version-1 status has none of the three (they stay at their defaults and
    are absent from its canonical JSON)."""

    state: str = "idle"
    battery_pct: int = 255
    firmware: str = "1.0.0"
    mtu: int = 23
    captures_held: int = 0
    oldest_capture_id: int = 0xFFFF
    last_result: str = "ok"
    last_peak_speed_cmps: int = 0xFFFF
    status_version: int = 2
    imu: str = "unknown"
    highg: str = "none"
    # 0 = not measured; 65535 = 65535 bytes or more (the device saturates).
    free_heap_bytes: int = 0
    # Version 3 (continuous mode and the session vault): absent from a version 1 or 2 value.
    mode: str = "button"          # vault_flags bit 0: "continuous" (throws detected) or "button"
    vault_capacity: int = 0       # throws the flash vault holds at most (captures_held counts them)
    vault_full: bool = False
    vault_storage_error: bool = False

    def to_canonical(self) -> dict:
        out = {
            "battery_pct": self.battery_pct,
            "captures_held": self.captures_held,
            "firmware": self.firmware,
            "last_peak_speed_cmps": self.last_peak_speed_cmps,
            "last_result": self.last_result,
            "mtu": self.mtu,
            "oldest_capture_id": self.oldest_capture_id,
            "state": self.state,
            "status_version": self.status_version,
        }
        if self.status_version >= 2:
            out.update(free_heap_bytes=self.free_heap_bytes, highg=self.highg, imu=self.imu)
        if self.status_version >= 3:
            out.update(mode=self.mode, vault_capacity=self.vault_capacity,
                       vault_full=self.vault_full, vault_storage_error=self.vault_storage_error)
        return dict(sorted(out.items()))

    @classmethod
    def from_canonical(cls, d: dict) -> Status:
        keys = ["state", "battery_pct", "firmware", "mtu", "captures_held", "oldest_capture_id",
                "last_result", "last_peak_speed_cmps", "status_version"]
        if d.get("status_version") != 1:
            keys += ["imu", "highg", "free_heap_bytes"]
        if d.get("status_version", 0) >= 3:
            keys += ["mode", "vault_capacity", "vault_full", "vault_storage_error"]
        return cls(**{k: d[k] for k in keys})




BYTES_FIELDS = frozenset({"secret"})  # bytes in Python, lowercase hex in the canonical JSON


@dataclass
class Command:
    """A `control` write. Only the fields of `op` are meaningful; the rest stay None."""

    op: str
    capture_id: int | None = None
    from_seq: int | None = None
    to_seq: int | None = None
    crc32: int | None = None
    unix_ms: int | None = None
    key_id: int | None = None       # set_secret
    secret: bytes | None = None     # set_secret
    mode: int | None = None         # set_mode: index into MODES
    throw_id: int | None = None     # delete_throw

    def to_canonical(self) -> dict:
        out: dict[str, Any] = {"op": self.op}
        for name, _ in COMMANDS[self.op][1]:
            value = getattr(self, name)
            out[name] = value.hex() if name in BYTES_FIELDS else value
        return out

    @classmethod
    def from_canonical(cls, d: dict) -> Command:
        return cls(**{k: bytes.fromhex(v) if k in BYTES_FIELDS else v for k, v in d.items()})

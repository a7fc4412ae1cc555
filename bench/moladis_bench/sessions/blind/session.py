"""The function API: plan, build and record a session; write the CSV and the ground truth."""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from .body import Body
from .builder import Truth
from .sensor import Recording, SensorModel, draw_sensor, record, sample_times_us, write_capture_csv
from .timeline import SessionPlan, build_session, plan_session

GENERATOR = "moladis_bench.sessions.blind"
GENERATOR_VERSION = 1


@dataclass
class Session:
    plan: SessionPlan
    body: Body  # the true motion: body.pose(t) and body.true_signals via .body.true_signals
    truth: Truth
    sensor: SensorModel
    recording: Recording
    duration_s: float

    def truth_json(self) -> dict:
        rec = self.recording
        t_s = rec.time_us * 1e-6
        throws = []
        for tr in self.truth.throws:
            sel = (t_s >= tr["windup_start_s"]) & (t_s <= tr["rest_start_s"])
            throws.append({**tr,
                           "accel_clipped_samples": int(rec.accel_clipped[sel].sum()),
                           "gyro_clipped_samples": int(rec.gyro_clipped[sel].sum())})
        a = self.body.athlete
        return {
            "generator": GENERATOR, "generator_version": GENERATOR_VERSION,
            "seed": self.plan.seed, "minutes": self.plan.minutes,
            "duration_s": round(self.duration_s, 4), "samples": int(len(rec.time_us)),
            "hand": "left" if a.left_handed else "right",
            "time_base": "seconds on the CSV's time_s clock (0 at the first sample)",
            "athlete": {k: round(v, 4) if isinstance(v, float) else v for k, v in asdict(a).items()},
            "speed_level_mps": round(self.plan.speed_level_mps, 3),
            "standing_throws": self.plan.standing_throws,
            "sensor": self.sensor.describe(),
            "mount_rotation": np.round(self.body.mount, 6).tolist(),
            "throws": throws,
            "activities": self.truth.activities,
            "still_intervals": self.truth.stills,
            "clipped_samples": {"accel": int(rec.accel_clipped.sum()),
                                "gyro": int(rec.gyro_clipped.sum())},
        }

    def write(self, out_dir: str | Path, name: str = "session") -> tuple[Path, Path]:
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        csv_path, json_path = out / f"{name}.csv", out / f"{name}.truth.json"
        write_capture_csv(csv_path, self.recording, self.sensor)
        json_path.write_text(json.dumps(self.truth_json(), indent=1) + "\n", encoding="utf-8")
        return csv_path, json_path


def generate_session(seed: int, minutes: float = 30.0, throws: int | None = None,
                     hand: str = "right", sensor: str = "LSM9DS1", mag: bool = False,
                     standing_throws: int | None = None, accel_clip_g: float = 16.0) -> Session:
    """Deterministic in every argument. `throws` None draws 20-40 per hour; `standing_throws`
    None makes 40 % of sessions open with 2-5 standing throws."""
    plan = plan_session(seed, minutes, throws, hand, standing_throws)
    sb = build_session(plan)
    duration = max(plan.minutes * 60, sb.t)
    sensor_model = draw_sensor(np.random.default_rng([seed, 3]), sensor, accel_clip_g)
    times = sample_times_us(sensor_model, duration, seed)
    rec = record(sb.body, sensor_model, times, with_mag=mag)
    return Session(plan=plan, body=sb.body, truth=sb.truth, sensor=sensor_model, recording=rec,
                   duration_s=float(times[-1] * 1e-6))

"""`moladis demo seed`: a demo coach, a squad of six athletes, three months of simulated throws.

Fast and idempotent. A pool of distinct simulated throws is processed by the pipeline once (the
simulator's capture logs for the default plan ship beside this module, demo_pool.json.xz: the
simulator is ~0.25 s of CPU a throw, most of the seed; other plans simulate on every core); each
demo throw takes the pool throw
nearest to the speed its athlete would reach that day, re-stamped with its own time and capture
id (a new header frame and a new SessionEnd CRC around the pool throw's sample frames, built
with the codec's own pieces), so every stored capture log is a real, distinct log that decodes,
stored with the pipeline's result for those samples. All rows go in as one bulk insert. Throw
ids are UUID5 of their place in the plan, so a second run adds nothing. Every throw lies in the
past of the moment the seed ran.
"""

from __future__ import annotations

import base64
import datetime as dt
import json
import lzma
import math
import os
import struct
import uuid
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from sqlalchemy import select
from sqlalchemy.orm import Session

from moladis.app.core.security import hash_password
from moladis.app.crud.devices import upsert_capture_device
from moladis.app.crud.throws import PackedSamples, Processed, build_throw_rows, pack_samples, process_session
from moladis.app.models import Athlete, Role, Squad, Throw, TrainingSession, User
from moladis.frames import Session as CaptureSession
from moladis.frames import SessionEnd, SessionHeader, capture_log_from_imu, decode_capture_log
from moladis.frames.stream import T_END, T_HEADER, chunk_stream, encode_stream, end_body, frame, header_body, log_from_records
from moladis.kinematics import simulate_throw

DEMO_EMAIL = "coach@demo.moladis.org"
DEMO_ATHLETE_EMAIL = "ana@demo.moladis.org"
DEMO_PASSWORD = "moladis-demo"
DEMO_NAMESPACE = uuid.UUID("4d4f4c41-0000-4a8e-9c1b-2f5d3e7a6b10")
DEMO_DEVICE_ID = bytes.fromhex("d0e0000000a1")

# name, implement (kg), starting peak hand speed (m/s), gain over the period (m/s)
ATHLETES = (
    ("Ana Ruiz", 1.0, 17.0, 1.2),
    ("Bea Marín", 1.0, 15.5, 0.8),
    ("Carla Vidal", 1.0, 18.5, 0.4),
    ("Diego Soto", 2.0, 19.0, 1.0),
    ("Eloy Pardo", 2.0, 20.5, 0.3),
    ("Fran Gil", 1.75, 16.5, 1.5),
)
THROWS_PER_SESSION = 4
SESSION_START = dt.time(17, 0)  # UTC; the athletes' throws follow 12 min apart, 2 min per throw
SESSION_SPAN = dt.timedelta(minutes=(len(ATHLETES) - 1) * 12 + (THROWS_PER_SESSION - 1) * 2 + 1)
END_FRAME_BYTES = 3 + 12
POOL_FILE = Path(__file__).with_name("demo_pool.json.xz")


@dataclass(frozen=True)
class Plan:
    weeks: int = 13
    sessions_per_week: int = 2
    # 12 speeds over 14.5..22.5 m/s, 0.73 m/s apart: each simulation is ~0.25 s of CPU, the
    # largest part of the seed's time (issue 11: <= 5 s on a 2-core machine).
    pool_size: int = 12

    @property
    def sessions(self) -> int:
        return self.weeks * self.sessions_per_week


@dataclass(frozen=True)
class PoolThrow:
    peak_speed_mps: float
    stream: bytes  # the canonical session stream; re-stamped per demo throw
    session: CaptureSession  # as decoded from its capture log
    processed: Processed
    packed: PackedSamples  # the same for every demo throw made from this one


def pool_log(index: int, speed_mps: float) -> bytes:
    """The capture log of pool throw `index`, straight from the simulator (~0.25 s of CPU)."""
    samples, _ = simulate_throw(9000 + index, release_speed_mps=speed_mps)
    return capture_log_from_imu(samples, sensor_model="LSM9DS1", device_id=DEMO_DEVICE_ID)


def _pool_throw(log: bytes) -> PoolThrow:
    session = decode_capture_log(log)
    processed = process_session(session)
    # The device's own trajectory (what the OLED shows), every 4th sample.
    r = processed.result
    rows = np.column_stack([r.position_m, r.velocity_mps, r.speed_mps])[::4]
    session.header.traj_stride = 4
    session.trajectory = [tuple(int(v) for v in row) for row in np.rint(rows * 1000.0).astype(np.int64)]
    stream = encode_stream(session)
    session = decode_capture_log(log_from_records(chunk_stream(stream, session.transport.chunk_bytes)))
    return PoolThrow(float(r.peak_speed_mps), stream, session, replace(processed, session=session),
                     pack_samples(session))


def pool_speeds(plan: Plan) -> list[float]:
    return [round(float(v), 6) for v in np.linspace(14.5, 22.5, plan.pool_size)]


def shipped_pool_logs(plan: Plan) -> list[bytes] | None:
    """The simulator's logs for the default plan, shipped beside this module (the simulator is
    most of the seed's CPU time); None when the plan asks for other speeds. A test checks they
    still are what `pool_log` makes; `python -m moladis.app.demo --write-pool` rewrites them."""
    if not POOL_FILE.is_file():
        return None
    shipped = json.loads(lzma.decompress(POOL_FILE.read_bytes()))
    if shipped["speeds_mps"] != pool_speeds(plan):
        return None
    return [base64.b64decode(text) for text in shipped["logs_b64"]]


def _simulated_logs(speeds: list[float]) -> list[bytes]:
    workers = min(os.cpu_count() or 1, len(speeds))
    if workers < 2:
        return [pool_log(i, v) for i, v in enumerate(speeds)]
    with ProcessPoolExecutor(max_workers=workers) as executor:  # one throw per core at a time
        return list(executor.map(pool_log, range(len(speeds)), speeds))


def _pool(plan: Plan) -> list[PoolThrow]:
    """Distinct simulated throws, 14.5..22.5 m/s, each processed by the pipeline here."""
    logs = shipped_pool_logs(plan) or _simulated_logs(pool_speeds(plan))
    return [_pool_throw(log) for log in logs]


def write_pool(plan: Plan = Plan()) -> Path:
    speeds = pool_speeds(plan)
    logs = _simulated_logs(speeds)
    body = {"format": 1, "simulator_seeds": [9000 + i for i in range(len(speeds))], "speeds_mps": speeds,
            "logs_b64": [base64.b64encode(log).decode() for log in logs]}
    POOL_FILE.write_bytes(lzma.compress(json.dumps(body).encode(), preset=9))
    return POOL_FILE


def restamp(base: PoolThrow, *, start_unix_ms: int, capture_id: int) -> tuple[bytes, CaptureSession]:
    """The capture log of `base` with a new start time and capture id, and the session it
    decodes to: a new header frame (fixed size) and SessionEnd CRC around the same sample
    frames, which is what `encode_capture_log` would produce, without re-packing every sample."""
    header: SessionHeader = replace(base.session.header, start_unix_ms=start_unix_ms, capture_id=capture_id)
    head = frame(T_HEADER, header_body(header))
    before_end = head + base.stream[len(head):-END_FRAME_BYTES]
    end = base.session.end
    assert end is not None
    stream = before_end + frame(T_END, end_body(end.raw_count, end.traj_count, before_end))
    crc = struct.unpack_from("<I", stream, len(stream) - 4)[0]
    log = log_from_records(chunk_stream(stream, base.session.transport.chunk_bytes))
    return log, replace(base.session, header=header, end=SessionEnd(end.raw_count, end.traj_count, crc))


def _get_or_create_user(db: Session, email: str, role: Role, name: str, hashes: dict[str, str]) -> User:
    user = db.scalars(select(User).where(User.email == email)).first()
    if user is None:
        # Both demo logins share one password: hash it once (argon2 is slow on purpose).
        if "demo" not in hashes:
            hashes["demo"] = hash_password(DEMO_PASSWORD)
        user = User(email=email, hashed_password=hashes["demo"], role=role.value, full_name=name,
                    is_demo=True)
        db.add(user)
        db.flush()
    return user


def session_start(day: dt.date, now: dt.datetime) -> dt.datetime:
    """17:00 UTC that day, or earlier on the seed's own day so its last throw is already past."""
    start = dt.datetime.combine(day, SESSION_START, dt.UTC)
    latest = (now - SESSION_SPAN).replace(second=0, microsecond=0)
    return min(start, latest)


def seed_demo(db: Session, plan: Plan = Plan(), *, now: dt.datetime | None = None) -> str:
    now = now or dt.datetime.now(dt.UTC)
    hashes: dict[str, str] = {}
    coach = _get_or_create_user(db, DEMO_EMAIL, Role.coach, "Demo Coach", hashes)
    ana_login = _get_or_create_user(db, DEMO_ATHLETE_EMAIL, Role.athlete, "Ana Ruiz", hashes)
    squad = db.scalars(select(Squad).where(Squad.coach_id == coach.id, Squad.is_demo.is_(True))).first()
    if squad is None:
        squad = Squad(name="Demo squad", coach_id=coach.id, is_demo=True)
        db.add(squad)
        db.flush()
    athletes = []
    for k, (name, *_rest) in enumerate(ATHLETES):
        athlete = db.scalars(select(Athlete).where(Athlete.squad_id == squad.id, Athlete.name == name)).first()
        if athlete is None:
            athlete = Athlete(squad_id=squad.id, name=name, birth_year=2004 + k % 4, is_demo=True,
                              user_id=ana_login.id if k == 0 else None)
            db.add(athlete)
            db.flush()
        athletes.append(athlete)

    sessions = []
    starts = []
    for s in range(plan.sessions):
        tag = f"demo-session-{s}"
        row = db.scalars(select(TrainingSession).where(TrainingSession.squad_id == squad.id,
                                                       TrainingSession.notes == tag)).first()
        if row is None:
            days_back = round((plan.sessions - 1 - s) * 7 / plan.sessions_per_week)
            day = session_start((now - dt.timedelta(days=days_back)).date(), now).date()
            row = TrainingSession(squad_id=squad.id, date=day, place="Demo track", notes=tag, is_demo=True)
            db.add(row)
            db.flush()
        sessions.append(row)
        starts.append(session_start(row.date, now))
    db.commit()

    wanted = {
        uuid.uuid5(DEMO_NAMESPACE, f"{a}/{s}/{t}"): (a, s, t)
        for a in range(len(ATHLETES)) for s in range(plan.sessions) for t in range(THROWS_PER_SESSION)
    }
    have = set(db.scalars(select(Throw.id).where(Throw.id.in_(list(wanted)))))
    missing = [k for k in wanted if k not in have]
    if missing:
        pool = _pool(plan)
        speeds = np.array([p.peak_speed_mps for p in pool])
        device = upsert_capture_device(db, user=coach, header=pool[0].session.header, athlete_id=athletes[0].id)
        rng = np.random.default_rng(20261213)
        rows = []
        for throw_id in missing:
            a, s, t = wanted[throw_id]
            _name, kg, start_mps, gain_mps = ATHLETES[a]
            progress = s / max(plan.sessions - 1, 1)
            light = s % 4 == 3  # every fourth session with a lighter implement: faster arm
            target = start_mps + gain_mps * progress + (0.8 if light else 0.0) + rng.normal(0.0, 0.45)
            base = pool[int(np.argmin(np.abs(speeds - target)))]
            when = starts[s] + dt.timedelta(minutes=a * 12 + t * 2)
            log, decoded = restamp(base, start_unix_ms=int(when.timestamp() * 1000),
                                   capture_id=(a * 1000 + s * 10 + t) % 65535)
            peak = base.processed.result.peak_speed_mps
            distance = round(peak * peak * math.sin(math.radians(70)) / 9.80665 * 0.95, 2) if t == 0 else None
            rows.extend(build_throw_rows(
                uploader_id=coach.id, device_id=device.id if device is not None else None, throw_id=throw_id, athlete_id=athletes[a].id,
                session_id=sessions[s].id, implement_kg=kg - (0.25 if light else 0.0),
                measured_distance_m=distance, notes="demo", log=log,
                processed=replace(base.processed, session=decoded), is_demo=True, packed=base.packed,
            ))
        db.add_all(rows)  # one unit of work: the ORM batches each table's INSERTs
        db.commit()
    total = len(wanted)
    return (f"demo: squad '{squad.name}' with {len(athletes)} athletes, {plan.sessions} sessions, "
            f"{total} throws ({len(missing)} added, {total - len(missing)} already there)")


def remove_demo(db: Session) -> str:
    """Everything `seed_demo` made (rows marked `is_demo`), and what hangs off the demo logins:
    their squads (with athletes, sessions and throws) and devices. Real rows stay; a real throw
    made with the demo device keeps its data and loses only the device link."""
    from sqlalchemy import delete, func, or_

    from moladis.app.crud.summaries import rebuild as rebuild_summaries
    from moladis.app.models import Device

    demo_users = select(User.id).where(User.is_demo.is_(True))
    demo_squads = select(Squad.id).where(or_(Squad.is_demo.is_(True), Squad.coach_id.in_(demo_users)))
    demo_athletes = select(Athlete.id).where(or_(Athlete.is_demo.is_(True), Athlete.squad_id.in_(demo_squads)))
    throws = db.scalar(select(func.count(Throw.id)).where(
        or_(Throw.is_demo.is_(True), Throw.athlete_id.in_(demo_athletes))))
    touched = db.scalars(select(Throw.athlete_id).where(Throw.is_demo.is_(True)).distinct()).all()
    # Children first, so the result never depends on the database's own cascades.
    db.execute(delete(Throw).where(or_(Throw.is_demo.is_(True), Throw.athlete_id.in_(demo_athletes))))
    athletes = db.execute(delete(Athlete).where(Athlete.id.in_(demo_athletes))).rowcount
    db.execute(delete(TrainingSession).where(or_(TrainingSession.is_demo.is_(True),
                                                 TrainingSession.squad_id.in_(demo_squads))))
    squads = db.execute(delete(Squad).where(Squad.id.in_(demo_squads))).rowcount
    db.execute(delete(Device).where(or_(Device.is_demo.is_(True), Device.owner_id.in_(demo_users))))
    users = db.execute(delete(User).where(User.is_demo.is_(True))).rowcount
    # A bulk delete passes the ORM by: recount the real athletes that lost demo throws.
    rebuild_summaries(db.connection(), athlete_ids=db.scalars(select(Athlete.id).where(Athlete.id.in_(touched))).all())
    db.commit()
    return f"demo removed: {users} logins, {squads} squads, {athletes} athletes, {throws} throws"


if __name__ == "__main__":
    import sys

    if sys.argv[1:] != ["--write-pool"]:
        raise SystemExit("usage: python -m moladis.app.demo --write-pool")
    print(f"wrote {write_pool()}")

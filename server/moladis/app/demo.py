"""`moladis demo seed`: a demo coach, a squad of six athletes, three months of simulated throws.

Fast and idempotent: a pool of distinct throws is simulated once (the simulator is the slow
part, ~0.2 s a throw), each demo throw takes the pool throw nearest to the speed its athlete
would reach that day, re-stamped with its own time and capture id so every stored capture log
is a real, distinct log that decodes, and is stored with the pipeline's result for those
samples. Throw ids are UUID5 of their place in the plan, so a second run adds nothing.
"""

from __future__ import annotations

import datetime as dt
import math
import uuid
from dataclasses import dataclass, replace

import numpy as np
from sqlalchemy import select
from sqlalchemy.orm import Session

from moladis.app.core.security import hash_password
from moladis.app.crud.throws import Processed, process_session, store_throw
from moladis.app.models import Athlete, Role, Squad, Throw, TrainingSession, User
from moladis.frames import Session as CaptureSession
from moladis.frames import capture_log_from_imu, decode_capture_log, encode_capture_log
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


@dataclass(frozen=True)
class Plan:
    weeks: int = 13
    sessions_per_week: int = 2
    pool_size: int = 36

    @property
    def sessions(self) -> int:
        return self.weeks * self.sessions_per_week


def _pool(plan: Plan) -> list[tuple[float, CaptureSession, Processed]]:
    """(peak speed, decoded session, processed) for distinct simulated throws, 14..23 m/s."""
    out = []
    for i, speed in enumerate(np.linspace(14.0, 23.0, plan.pool_size)):
        samples, _ = simulate_throw(9000 + i, release_speed_mps=float(speed))
        session = decode_capture_log(capture_log_from_imu(samples, sensor_model="LSM9DS1", device_id=DEMO_DEVICE_ID))
        processed = process_session(session)
        # The device's own trajectory (what the OLED shows), every 4th sample.
        r = processed.result
        rows = np.column_stack([r.position_m, r.velocity_mps, r.speed_mps])[::4]
        session.header.traj_stride = 4
        session.trajectory = [tuple(int(v) for v in row) for row in np.rint(rows * 1000.0).astype(np.int64)]
        out.append((float(r.peak_speed_mps), session, processed))
    return out


def _get_or_create_user(db: Session, email: str, role: Role, name: str) -> User:
    user = db.scalars(select(User).where(User.email == email)).first()
    if user is None:
        user = User(email=email, hashed_password=hash_password(DEMO_PASSWORD), role=role.value, full_name=name,
                    is_demo=True)
        db.add(user)
        db.flush()
    return user


def seed_demo(db: Session, plan: Plan = Plan(), *, today: dt.date | None = None) -> str:
    coach = _get_or_create_user(db, DEMO_EMAIL, Role.coach, "Demo Coach")
    ana_login = _get_or_create_user(db, DEMO_ATHLETE_EMAIL, Role.athlete, "Ana Ruiz")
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

    today = today or dt.datetime.now(dt.UTC).date()
    sessions = []
    for s in range(plan.sessions):
        tag = f"demo-session-{s}"
        row = db.scalars(select(TrainingSession).where(TrainingSession.squad_id == squad.id,
                                                       TrainingSession.notes == tag)).first()
        if row is None:
            days_back = round((plan.sessions - 1 - s) * 7 / plan.sessions_per_week)
            row = TrainingSession(squad_id=squad.id, date=today - dt.timedelta(days=days_back),
                                  place="Demo track", notes=tag, is_demo=True)
            db.add(row)
            db.flush()
        sessions.append(row)
    db.commit()

    wanted = {
        uuid.uuid5(DEMO_NAMESPACE, f"{a}/{s}/{t}"): (a, s, t)
        for a in range(len(ATHLETES)) for s in range(plan.sessions) for t in range(THROWS_PER_SESSION)
    }
    have = set(db.scalars(select(Throw.id).where(Throw.id.in_(list(wanted)))))
    missing = [k for k in wanted if k not in have]
    if missing:
        pool = _pool(plan)
        speeds = np.array([p[0] for p in pool])
        rng = np.random.default_rng(20261213)
        for n, throw_id in enumerate(missing):
            a, s, t = wanted[throw_id]
            _name, kg, start_mps, gain_mps = ATHLETES[a]
            progress = s / max(plan.sessions - 1, 1)
            light = s % 4 == 3  # every fourth session with a lighter implement: faster arm
            target = start_mps + gain_mps * progress + (0.8 if light else 0.0) + rng.normal(0.0, 0.45)
            _speed, base, processed = pool[int(np.argmin(np.abs(speeds - target)))]
            when = dt.datetime.combine(sessions[s].date, dt.time(17, 0), dt.UTC) + dt.timedelta(
                minutes=a * 12 + t * 2)
            session = replace(base, header=replace(base.header, start_unix_ms=int(when.timestamp() * 1000),
                                                   capture_id=(a * 1000 + s * 10 + t) % 65535))
            log = encode_capture_log(session)
            decoded = decode_capture_log(log)  # what the server would store for this upload
            peak = processed.result.peak_speed_mps
            distance = round(peak * peak * math.sin(math.radians(70)) / 9.80665 * 0.95, 2) if t == 0 else None
            store_throw(
                db, user=coach, throw_id=throw_id, athlete_id=athletes[a].id, session_id=sessions[s].id,
                implement_kg=kg - (0.25 if light else 0.0), measured_distance_m=distance, notes="demo",
                log=log, processed=replace(processed, session=decoded), is_demo=True, commit=False,
            )
            if n % 100 == 99:
                db.commit()
        db.commit()
    total = len(wanted)
    return (f"demo: squad '{squad.name}' with {len(athletes)} athletes, {plan.sessions} sessions, "
            f"{total} throws ({len(missing)} added, {total - len(missing)} already there)")


def remove_demo(db: Session) -> str:
    """Everything `seed_demo` made (rows marked `is_demo`), and what hangs off the demo logins:
    their squads (with athletes, sessions and throws) and devices. Real rows stay; a real throw
    made with the demo device keeps its data and loses only the device link."""
    from sqlalchemy import delete, func, or_

    from moladis.app.models import Device

    demo_users = select(User.id).where(User.is_demo.is_(True))
    demo_squads = select(Squad.id).where(or_(Squad.is_demo.is_(True), Squad.coach_id.in_(demo_users)))
    demo_athletes = select(Athlete.id).where(or_(Athlete.is_demo.is_(True), Athlete.squad_id.in_(demo_squads)))
    throws = db.scalar(select(func.count(Throw.id)).where(
        or_(Throw.is_demo.is_(True), Throw.athlete_id.in_(demo_athletes))))
    # Children first, so the result never depends on the database's own cascades.
    db.execute(delete(Throw).where(or_(Throw.is_demo.is_(True), Throw.athlete_id.in_(demo_athletes))))
    athletes = db.execute(delete(Athlete).where(Athlete.id.in_(demo_athletes))).rowcount
    db.execute(delete(TrainingSession).where(or_(TrainingSession.is_demo.is_(True),
                                                 TrainingSession.squad_id.in_(demo_squads))))
    squads = db.execute(delete(Squad).where(Squad.id.in_(demo_squads))).rowcount
    db.execute(delete(Device).where(or_(Device.is_demo.is_(True), Device.owner_id.in_(demo_users))))
    users = db.execute(delete(User).where(User.is_demo.is_(True))).rowcount
    db.commit()
    return f"demo removed: {users} logins, {squads} squads, {athletes} athletes, {throws} throws"

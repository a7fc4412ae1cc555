"""Test helpers: users with tokens, squads and athletes written straight to the database."""

from __future__ import annotations

import base64
import random
import uuid
from dataclasses import dataclass
from pathlib import Path

from sqlalchemy.orm import Session

from moladis.app.crud.logins import issue_token
from moladis.app.models import Athlete, Squad, User

SECRET = "test-secret-key-0123456789abcdef"
PASSWORD = "correct horse battery"
REPO_ROOT = Path(__file__).resolve().parents[3]


@dataclass
class Actor:
    user: User
    headers: dict[str, str]

    @property
    def id(self) -> int:
        return self.user.id


class World:
    """Builds users, squads and athletes straight into the database for a test."""

    def __init__(self, db: Session, password_hash: str) -> None:
        self.db = db
        self.password_hash = password_hash
        self._n = 0

    def user(self, role: str, email: str | None = None, created_by: Actor | None = None) -> Actor:
        self._n += 1
        user = User(email=(email or f"{role}{self._n}@example.org").lower(), hashed_password=self.password_hash, role=role,
                    created_by_id=created_by.id if created_by else None)
        self.db.add(user)
        self.db.commit()
        token = issue_token(self.db, user=user, secret_key=SECRET, expire_minutes=60)
        return Actor(user, {"Authorization": f"Bearer {token}"})

    def squad(self, coach: Actor, name: str = "Squad") -> Squad:
        squad = Squad(name=name, coach_id=coach.id)
        self.db.add(squad)
        self.db.commit()
        return squad

    def athlete(self, squad: Squad, name: str = "Athlete", login: Actor | None = None) -> Athlete:
        athlete = Athlete(squad_id=squad.id, name=name, user_id=login.id if login else None)
        self.db.add(athlete)
        self.db.commit()
        return athlete


_IDS = random.Random(20261213)  # client-style UUIDs, but reproducible run to run


def new_throw_id() -> uuid.UUID:
    return uuid.UUID(int=_IDS.getrandbits(128), version=4)


def upload_body(athlete_id: int, log: bytes, **extra) -> dict:  # noqa: ANN003
    body = {
        "id": str(extra.pop("id", new_throw_id())),
        "athlete_id": athlete_id,
        "implement_kg": extra.pop("implement_kg", 2.0),
        "capture_log_b64": base64.b64encode(log).decode(),
    }
    body.update(extra)
    return body




def add_metric_rows(db: Session, athlete: Athlete, rows) -> list[uuid.UUID]:  # noqa: ANN001
    """Throw rows with given (captured_at, implement_kg, peak_speed_mps), no capture data: enough
    for trends and squad views, which read only these columns."""
    from moladis.app.models import Throw

    ids = []
    for captured_at, kg, speed in rows:
        throw = Throw(id=new_throw_id(), athlete_id=athlete.id, captured_at=captured_at, implement_kg=kg,
                      peak_speed_mps=speed, flags=[])
        db.add(throw)
        ids.append(throw.id)
    db.commit()
    return ids

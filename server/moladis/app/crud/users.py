"""Users and login (with the database-backed rate limit)."""

from __future__ import annotations

import datetime as dt

from sqlalchemy import delete, func, select
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from moladis.app.core.security import dummy_hash, hash_password, verify_password
from moladis.app.crud.errors import ConflictError
from moladis.app.models import Athlete, LoginAttempt, Role, User, utcnow


def normalize_email(email: str) -> str:
    return email.strip().lower()


def get_user_by_email(db: Session, *, email: str) -> User | None:
    return db.scalars(select(User).where(User.email == normalize_email(email))).first()


def create_user(
    db: Session, *, email: str, password: str, role: Role | str, full_name: str = "", is_demo: bool = False
) -> User:
    user = User(
        email=normalize_email(email),
        hashed_password=hash_password(password),
        role=Role(role).value,
        full_name=full_name,
        is_demo=is_demo,
    )
    db.add(user)
    try:
        db.flush()
    except IntegrityError:
        db.rollback()
        raise ConflictError("A user with this email already exists") from None
    return user


def linked_athlete_id(db: Session, *, user: User) -> int | None:
    return db.scalar(select(Athlete.id).where(Athlete.user_id == user.id))


class LoginThrottled(Exception):
    def __init__(self, retry_after_s: int) -> None:
        super().__init__("Too many login attempts")
        self.retry_after_s = retry_after_s


def authenticate(
    db: Session, *, email: str, password: str, client_ip: str, max_attempts: int, window_s: int
) -> User | None:
    """The user for good credentials, None for bad ones; raises LoginThrottled after
    `max_attempts` failures for this email from this address within `window_s`.

    Failures are rows in the database, so all workers (and restarts) count together.
    """
    key = f"{normalize_email(email)}|{client_ip}"
    now = utcnow()
    since = now - dt.timedelta(seconds=window_s)
    db.execute(delete(LoginAttempt).where(LoginAttempt.attempted_at < since))
    failures, oldest = db.execute(
        select(func.count(LoginAttempt.id), func.min(LoginAttempt.attempted_at)).where(
            LoginAttempt.key == key, LoginAttempt.attempted_at >= since
        )
    ).one()
    if failures >= max_attempts:
        db.commit()
        oldest = oldest.replace(tzinfo=dt.UTC) if oldest.tzinfo is None else oldest
        raise LoginThrottled(max(1, int((oldest - since).total_seconds()) + 1))
    user = get_user_by_email(db, email=email)
    ok = verify_password(password, user.hashed_password if user else dummy_hash())
    if user is None or not ok or not user.is_active:
        db.add(LoginAttempt(key=key, attempted_at=now))
        db.commit()
        return None
    db.execute(delete(LoginAttempt).where(LoginAttempt.key == key))
    db.commit()
    return user

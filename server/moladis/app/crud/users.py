"""Users and login (with the database-backed rate limit)."""

from __future__ import annotations

from sqlalchemy import select
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from moladis.app.core.security import dummy_hash, hash_password, verify_password
from moladis.app.crud.errors import ConflictError
from moladis.app.crud import login_throttle
from moladis.app.crud.login_throttle import LoginThrottled
from moladis.app.models import Athlete, Role, User, new_token_key


def normalize_email(email: str) -> str:
    return email.strip().lower()


def get_user_by_email(db: Session, *, email: str) -> User | None:
    return db.scalars(select(User).where(User.email == normalize_email(email))).first()


def create_user(
    db: Session, *, email: str, password: str, role: Role | str, full_name: str = "", is_demo: bool = False,
    created_by: User | None = None,
) -> User:
    user = User(
        created_by_id=created_by.id if created_by else None,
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


MAX_EMAIL_CHARS = 320  # the users.email column; longer cannot be anyone's


def authenticate(
    db: Session, *, email: str, password: str, client_ip: str, max_attempts: int, window_s: int
) -> User | None:
    """The user for good credentials, None for bad ones; raises LoginThrottled while the
    attempt's keys are backing off (crud/login_throttle.py says the policy and its numbers).

    The argon2 check runs with no transaction open, so it never holds SQLite's write lock.
    """
    email = normalize_email(email)[:MAX_EMAIL_CHARS + 1]  # too long to match, short enough to store
    attempt = login_throttle.begin(
        db, email=email[:MAX_EMAIL_CHARS], client_ip=client_ip, pair_free=max_attempts, window_s=window_s)
    user = get_user_by_email(db, email=email) if len(email) <= MAX_EMAIL_CHARS else None
    db.commit()  # ends the read: nothing is held while argon2 runs
    ok = verify_password(password, user.hashed_password if user else dummy_hash())
    succeeded = user is not None and ok and user.is_active
    login_throttle.finish(db, attempt=attempt, succeeded=succeeded)
    return user if succeeded else None


def set_active(db: Session, *, user: User, active: bool) -> User:
    """Deactivating replaces the token key, so every token issued before stops at once (and
    stays dead if the user is activated again)."""
    if user.is_active and not active:
        user.token_key = new_token_key()
    user.is_active = active
    db.commit()
    return user

"""Users and login (with the database-backed rate limit)."""

from __future__ import annotations

import datetime as dt

from sqlalchemy import delete, func, select
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from moladis.app.core.security import dummy_hash, hash_password, verify_password
from moladis.app.crud.errors import ConflictError
from moladis.app.models import Athlete, LoginAttempt, Role, User, new_token_key, utcnow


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


class LoginThrottled(Exception):
    def __init__(self, retry_after_s: int) -> None:
        super().__init__("Too many login attempts")
        self.retry_after_s = retry_after_s


# An address may try more emails than an email may be tried: a squad behind one NAT logs in
# together; a guesser rotating emails from one address is still stopped.
ADDRESS_FACTOR = 4
MAX_EMAIL_CHARS = 320  # the users.email column; longer cannot be anyone's


def _window_count(db: Session, column, value: str, since: dt.datetime):  # noqa: ANN001, ANN202
    return db.execute(
        select(func.count(LoginAttempt.id), func.min(LoginAttempt.attempted_at)).where(
            column == value, LoginAttempt.attempted_at >= since
        )
    ).one()


def _retry_after_s(oldest: dt.datetime, since: dt.datetime) -> int:
    oldest = oldest.replace(tzinfo=dt.UTC) if oldest.tzinfo is None else oldest
    return max(1, int((oldest - since).total_seconds()) + 1)


def authenticate(
    db: Session, *, email: str, password: str, client_ip: str, max_attempts: int, window_s: int
) -> User | None:
    """The user for good credentials, None for bad ones; raises LoginThrottled once the email
    has had `max_attempts` attempts (from any address), or the address ADDRESS_FACTOR times
    that (for any email), within `window_s`.

    The attempt is written and committed before it is counted, and counted before the password
    is checked: of N parallel guesses the k-th to commit counts at least k, so no more than the
    limit ever reach the check (a count-then-insert let them all through). The argon2 check runs
    with no transaction open, so it never holds SQLite's write lock. A good login then removes
    the email's attempts.
    """
    email = normalize_email(email)[:MAX_EMAIL_CHARS + 1]  # too long to match, short enough to store
    address = client_ip[:64]
    now = utcnow()
    since = now - dt.timedelta(seconds=window_s)
    db.execute(delete(LoginAttempt).where(LoginAttempt.attempted_at < since))
    attempt = LoginAttempt(email=email[:MAX_EMAIL_CHARS], address=address, attempted_at=now)
    db.add(attempt)
    db.commit()
    by_email, oldest_email = _window_count(db, LoginAttempt.email, attempt.email, since)
    by_address, oldest_address = _window_count(db, LoginAttempt.address, address, since)
    user = get_user_by_email(db, email=email) if len(email) <= MAX_EMAIL_CHARS else None
    db.commit()  # ends the read: nothing is held while argon2 runs
    if by_email > max_attempts:
        raise LoginThrottled(_retry_after_s(oldest_email, since))
    if by_address > max_attempts * ADDRESS_FACTOR:
        raise LoginThrottled(_retry_after_s(oldest_address, since))
    ok = verify_password(password, user.hashed_password if user else dummy_hash())
    if user is None or not ok or not user.is_active:
        return None
    db.execute(delete(LoginAttempt).where(LoginAttempt.email == attempt.email))
    db.commit()
    return user


def set_active(db: Session, *, user: User, active: bool) -> User:
    """Deactivating replaces the token key, so every token issued before stops at once (and
    stays dead if the user is activated again)."""
    if user.is_active and not active:
        user.token_key = new_token_key()
    user.is_active = active
    db.commit()
    return user

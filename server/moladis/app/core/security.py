"""Password hashing (argon2 via pwdlib) and signed, expiring access tokens (JWT, HS256)."""

from __future__ import annotations

import datetime as dt
import time
from dataclasses import dataclass
from functools import lru_cache

import jwt
from pwdlib import PasswordHash

ALGORITHM = "HS256"


@lru_cache(maxsize=1)
def _hasher() -> PasswordHash:
    return PasswordHash.recommended()


def hash_password(password: str) -> str:
    return _hasher().hash(password)


def verify_password(password: str, hashed: str) -> bool:
    return _hasher().verify(password, hashed)


# Verifying against this when the email is unknown keeps the response time the same, so the
# login endpoint does not reveal which emails exist.
@lru_cache(maxsize=1)
def dummy_hash() -> str:
    return hash_password("not-a-real-password")


def create_access_token(*, subject: str, session_id: str, secret_key: str, expire_minutes: int) -> str:
    """`subject` is the user's `token_key`: random and never reused, unlike a row id (SQLite
    hands a deleted user's id to the next user), and replaced when the user is deactivated.
    `session_id` names the login's row in auth_sessions, which logout ends (crud/logins.py)."""
    now = dt.datetime.now(dt.UTC)
    payload = {"sub": subject, "sid": session_id, "iat": now, "exp": now + dt.timedelta(minutes=expire_minutes)}
    return jwt.encode(payload, secret_key, algorithm=ALGORITHM)


@dataclass(frozen=True)
class TokenClaims:
    user_key: str
    session_id: str


def decode_access_token(token: str, *, secret_key: str) -> TokenClaims | None:
    """The user's token key and the session, or None for a bad, forged or expired token (or one
    naming a row id, as tokens did before revision 0002, or no session, before 0006).

    A token that verified once is remembered with its expiry: checking the signature and the
    claims again cost ~0.4 ms of every request, and what they prove cannot change while the
    token lives (the expiry is still compared on every use; whether its session is live is the
    database's answer, crud/logins.py, asked every time)."""
    known = _verified(token, secret_key)
    if known is None or known[1] <= time.time():
        return None
    return known[0]


VERIFIED_TOKENS_KEPT = 4096


@lru_cache(maxsize=VERIFIED_TOKENS_KEPT)
def _verified_once(token: str, secret_key: str) -> tuple[TokenClaims, float]:
    try:
        payload = jwt.decode(token, secret_key, algorithms=[ALGORITHM], options={"require": ["exp", "sub", "sid"]})
    except jwt.PyJWTError:
        raise _Refused from None
    subject, session_id = payload["sub"], payload["sid"]
    if not isinstance(subject, str) or len(subject) != 36 or not isinstance(session_id, str) or len(session_id) != 36:
        raise _Refused
    return TokenClaims(subject, session_id), float(payload["exp"])


class _Refused(Exception):
    """Not cached: a refused token is checked afresh each time (lru_cache keeps no exceptions)."""


def _verified(token: str, secret_key: str) -> tuple[TokenClaims, float] | None:
    try:
        return _verified_once(token, secret_key)
    except _Refused:
        return None

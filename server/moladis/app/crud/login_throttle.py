"""Login throttling (OWASP ASVS 4.0 2.2.1): slows password guessing without letting a stranger
lock anyone out (issue 24, row 1).

Policy, with its numbers:
- Only failed password checks count. An attempt refused by the throttle is not recorded, so
  hammering a throttled login renews nothing.
- Three keys, each with its own free failures within `window_s` (default one hour):
  (account, address) `max_attempts` (5), the address alone ADDRESS_FREE_FAILURES (20: a squad
  behind one club router mistypes too), the account alone ACCOUNT_FREE_FAILURES (30: guessing
  from many addresses).
- Past a key's free failures the next attempt waits BASE_BACKOFF_S (30 s) after the last
  failure, doubling with each further failure up to MAX_BACKOFF_S (15 min): about 13 guesses an
  hour on one account from one address, under ASVS's 100.
- An address that has logged in to the account within KNOWN_FOR_DAYS (30) is exempt from the
  address and account keys: the owner's phone or the club's Wi-Fi still gets in while a
  stranger fails on the account elsewhere, or fails on other accounts from the same network.
  Only the (account, address) key stops it, and only after its own failures.
- IPv6 addresses are keyed by their /64 (one host gets a whole /64 to rotate through).

What it does not do: a guesser on the same address as the owner, trying the owner's own
account, slows the owner there too (the two cannot be told apart without a device cookie); the
owner logs in from any other address.

Concurrency: each attempt is written ("pending") and committed before it counts the others, so
of N parallel guesses the k-th to commit sees at least k-1: past the free failures a pending
one in flight refuses the rest, and no more than the limit reach the password check.
"""

from __future__ import annotations

import datetime as dt
import ipaddress
import math
from dataclasses import dataclass

from sqlalchemy import and_, delete, func, or_, select
from sqlalchemy.orm import Session

from moladis.app.models import LoginAttempt, utcnow

ADDRESS_FREE_FAILURES = 20
ACCOUNT_FREE_FAILURES = 30
BASE_BACKOFF_S = 30
MAX_BACKOFF_S = 15 * 60
KNOWN_FOR_DAYS = 30
# A pending attempt older than this was cut off mid-check (a killed worker): it counts as failed.
PENDING_STALE_S = 60
IN_FLIGHT_RETRY_S = 1

PENDING, FAILED, SUCCEEDED = "pending", "failed", "ok"

clock = utcnow  # tests move it


class LoginThrottled(Exception):
    def __init__(self, retry_after_s: int) -> None:
        super().__init__(f"Too many login attempts; retry after {retry_after_s} s")
        self.retry_after_s = retry_after_s


def address_key(client_ip: str) -> str:
    """The address a limit counts: an IPv6 address's /64, any other string as it is (truncated
    to the column)."""
    try:
        ip = ipaddress.ip_address(client_ip)
    except ValueError:
        return client_ip[:64]
    if isinstance(ip, ipaddress.IPv6Address):
        if ip.ipv4_mapped is not None:
            return str(ip.ipv4_mapped)
        return str(ipaddress.IPv6Network(f"{ip}/64", strict=False))
    return str(ip)


def backoff_s(failures: int, *, free: int) -> int:
    """How long after the last failure the next attempt waits, once `failures` have been made."""
    if failures < free:
        return 0
    return min(MAX_BACKOFF_S, BASE_BACKOFF_S * 2 ** min(failures - free, 16))


@dataclass(frozen=True)
class _Row:
    email: str
    address: str
    at: dt.datetime
    outcome: str


def _wait_s(rows: list[_Row], *, free: int, now: dt.datetime) -> float:
    if len(rows) < free:
        return 0.0
    stale = now - dt.timedelta(seconds=PENDING_STALE_S)
    if any(r.outcome == PENDING and r.at > stale for r in rows):
        return IN_FLIGHT_RETRY_S  # past the free failures, one check at a time
    last = max(r.at for r in rows)
    return (last + dt.timedelta(seconds=backoff_s(len(rows), free=free)) - now).total_seconds()


def _aware(value: dt.datetime) -> dt.datetime:
    return value.replace(tzinfo=dt.UTC) if value.tzinfo is None else value


def begin(db: Session, *, email: str, client_ip: str, pair_free: int, window_s: int) -> LoginAttempt:
    """Record the attempt and decide: the pending row to finish with `finish`, or LoginThrottled
    (the row is removed again). Commits; holds nothing when it returns."""
    now = clock()
    address = address_key(client_ip)
    since = now - dt.timedelta(seconds=window_s)
    db.execute(delete(LoginAttempt).where(LoginAttempt.outcome != SUCCEEDED, LoginAttempt.attempted_at < since))
    db.execute(delete(LoginAttempt).where(
        LoginAttempt.outcome == SUCCEEDED, LoginAttempt.attempted_at < now - dt.timedelta(days=KNOWN_FOR_DAYS)))
    attempt = LoginAttempt(email=email, address=address, attempted_at=now, outcome=PENDING)
    db.add(attempt)
    db.commit()
    found = db.execute(
        select(LoginAttempt.email, LoginAttempt.address, LoginAttempt.attempted_at, LoginAttempt.outcome).where(
            or_(LoginAttempt.email == email, LoginAttempt.address == address),
            LoginAttempt.id != attempt.id,
            or_(LoginAttempt.outcome != SUCCEEDED, and_(LoginAttempt.email == email, LoginAttempt.address == address)),
        )
    ).all()
    db.commit()
    rows = [_Row(e, a, _aware(t), o) for e, a, t, o in found]
    known = any(r.outcome == SUCCEEDED for r in rows)
    counted = [r for r in rows if r.outcome != SUCCEEDED and r.at >= since]
    waits = [_wait_s([r for r in counted if r.email == email and r.address == address], free=pair_free, now=now)]
    if not known:
        waits.append(_wait_s([r for r in counted if r.address == address], free=ADDRESS_FREE_FAILURES, now=now))
        waits.append(_wait_s([r for r in counted if r.email == email], free=ACCOUNT_FREE_FAILURES, now=now))
    wait = max(waits)
    if wait > 0:
        db.execute(delete(LoginAttempt).where(LoginAttempt.id == attempt.id))
        db.commit()
        raise LoginThrottled(max(1, math.ceil(wait)))
    return attempt


def finish(db: Session, *, attempt: LoginAttempt, succeeded: bool) -> None:
    """A failure stays as a failure; a success clears the pair's failures and is remembered as
    the pair's one success (the address is known to the account from now on)."""
    pair = (LoginAttempt.email == attempt.email, LoginAttempt.address == attempt.address,
            LoginAttempt.id != attempt.id)
    stale = clock() - dt.timedelta(seconds=PENDING_STALE_S)
    in_flight = db.scalar(select(func.count(LoginAttempt.id)).where(
        *pair, LoginAttempt.outcome == PENDING, LoginAttempt.attempted_at > stale))
    # Forgive the pair's failures, unless guesses of the same pair are being checked right now:
    # clearing their rows would let the next parallel guesses past the limit.
    if succeeded and not in_flight:
        db.execute(delete(LoginAttempt).where(*pair))
    db.execute(
        LoginAttempt.__table__.update()
        .where(LoginAttempt.__table__.c.id == attempt.id)
        .values(outcome=SUCCEEDED if succeeded else FAILED)
    )
    db.commit()

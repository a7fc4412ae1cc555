"""Login sessions kept on the server (issue 24, row 13): a token names its session, logout
ends it, so a token copied from a login body stops with the logout and not 8 h later."""

from __future__ import annotations

import datetime as dt

from sqlalchemy import Select, bindparam, delete, select, update
from sqlalchemy.orm import Session

from moladis.app.core.security import TokenClaims, create_access_token
from moladis.app.crud.fastsql import Prebuilt, attach, table_columns
from moladis.app.models import AuthSession, User, utcnow


def issue_token(db: Session, *, user: User, secret_key: str, expire_minutes: int) -> str:
    """A new session for `user` and its token (commits). Ended sessions past their expiry are
    pruned here, so the table holds about one row per live login."""
    now = utcnow()
    db.execute(delete(AuthSession).where(AuthSession.expires_at < now))
    session = AuthSession(user_id=user.id, created_at=now, expires_at=now + dt.timedelta(minutes=expire_minutes))
    db.add(session)
    db.commit()
    return create_access_token(subject=user.token_key, session_id=session.id, secret_key=secret_key,
                               expire_minutes=expire_minutes)


def live_user_select(*columns) -> Select:  # noqa: ANN002
    """The token's user joined to its login session, if the session is live on the database at
    this very moment (logout and deactivation stop a token at once); `columns` are selected."""
    return select(*columns).select_from(User).join(AuthSession, AuthSession.user_id == User.id).where(
        User.token_key == bindparam("user_key"),
        AuthSession.id == bindparam("session_id"),
        AuthSession.revoked_at.is_(None),
        AuthSession.expires_at > bindparam("now", type_=AuthSession.expires_at.type),
    ).limit(1)


# Run on every authenticated request, so built once (crud/fastsql.py)
_LIVE_USER = Prebuilt(live_user_select(*table_columns(User)))


def user_for(db: Session, *, claims: TokenClaims) -> User | None:
    """The user a token names if its session is live (one query: the user joined to it)."""
    rows = _LIVE_USER.rows(db.connection(), user_key=claims.user_key, session_id=claims.session_id, now=utcnow())
    return attach(db, User, _LIVE_USER.columns, rows[0]) if rows else None


def end_session(db: Session, *, claims: TokenClaims) -> None:
    db.execute(update(AuthSession).where(AuthSession.id == claims.session_id).values(revoked_at=utcnow()))
    db.commit()

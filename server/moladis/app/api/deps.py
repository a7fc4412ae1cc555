"""Dependencies as named aliases. The `Visible*` ones resolve a path id to a row the current
user may see (through crud.access), so routes never repeat ownership checks."""

from __future__ import annotations

import uuid
from collections.abc import AsyncIterator, Callable
from typing import Annotated, TypeVar

from fastapi import Depends, HTTPException, Query, Request
from fastapi.security import OAuth2PasswordBearer
from starlette.concurrency import run_in_threadpool
from sqlalchemy.orm import Session

from moladis.app.core.config import Settings
from moladis.app.core.security import decode_access_token
from moladis.app.crud import access, logins
from moladis.app.crud.errors import NotFoundError
from moladis.app.crud.fastsql import read_only
from moladis.app.models import Athlete, Device, Squad, Throw, TrainingSession, User, utcnow

T = TypeVar("T")
# Not auto_error: the web app authenticates with the session cookie instead (SESSION_COOKIE,
# set by routes/auth.py at login).
oauth2_scheme = OAuth2PasswordBearer(tokenUrl="/api/auth/token", auto_error=False)

SESSION_COOKIE = "moladis_session"
CSRF_HEADER = "X-MOLADIS-CSRF"
SAFE_METHODS = frozenset({"GET", "HEAD", "OPTIONS"})
# Row ids fit PostgreSQL's INTEGER (and so SQLite's); a larger path id cannot name a row.
MAX_DB_ID = 2**31 - 1
# An optional id filter in a query string; out of range is a 422 naming the bound.
QueryId = Annotated[int | None, Query(ge=1, le=MAX_DB_ID)]


async def get_settings_dep(request: Request) -> Settings:
    # async: nothing to wait for, so no thread-pool hop (a sync dependency costs one per request)
    return request.app.state.settings


async def get_db(request: Request) -> AsyncIterator[Session]:
    """The request's session. async, so opening and closing it are not two thread-pool hops
    per request (each cost 1-2 ms CPU under TestClient on the loaded bench machine): making a
    Session connects to nothing, and by its close the route (api/release.py) and every
    dependency (release_connection) have given the connection back, so close() waits for no
    database, except after an error inside a route, where it rolls back."""
    db = request.app.state.sessionmaker()
    try:
        yield db
    finally:
        db.close()


SettingsDep = Annotated[Settings, Depends(get_settings_dep)]
SessionDep = Annotated[Session, Depends(get_db)]
TokenDep = Annotated[str | None, Depends(oauth2_scheme)]

CREDENTIALS_ERROR = "Could not validate credentials"


def request_token(request: Request, bearer: str | None) -> str:
    """The bearer token (API clients) or the session cookie (the web app). A cookie is sent by
    the browser on its own, so a write it authenticates must also carry the CSRF header, which
    a cross-site page cannot add (CORS is closed) and a form cannot send."""
    if bearer:
        return bearer
    cookie = request.cookies.get(SESSION_COOKIE)
    if not cookie:
        raise HTTPException(401, "Not authenticated", headers={"WWW-Authenticate": "Bearer"})
    if request.method not in SAFE_METHODS and not request.headers.get(CSRF_HEADER):
        raise HTTPException(403, f"Missing {CSRF_HEADER} header")
    return cookie


def authenticate(request: Request, db: Session, bearer: str | None) -> User:
    """The request's user, looked up once per request (kept in request.state): the Visible*
    dependencies authenticate in their own thread-pool job, so a route that needs only a visible
    row costs one job, not two (each ~0.5-2 ms CPU; bench/server-profile.md)."""
    user = getattr(request.state, "moladis_user", None)
    if user is not None:
        return user
    # The app's settings as get_settings_dep gives them (not a dependency here: each one FastAPI
    # solves per request costs its share of the fixed cost)
    settings: Settings = request.app.state.settings
    claims = decode_access_token(request_token(request, bearer), secret_key=settings.secret_key)
    user = logins.user_for(db, claims=claims) if claims is not None else None
    if user is None or not user.is_active:
        raise HTTPException(401, CREDENTIALS_ERROR, headers={"WWW-Authenticate": "Bearer"})
    request.state.moladis_user = user
    return user


class Deferred:
    """A dependency's database work, run at the start of the route's own thread-pool job
    (api/release.py) instead of in a job of its own. FastAPI runs every sync dependency as its
    own job, so a read that authenticated, checked access and then ran was two or three hops
    between the event loop and the thread pool, each with its hand-over of the GIL (issue 25
    round 6). The dependency itself is async and only records what to do; the route class runs
    the records in the order FastAPI solved them, so a bad token still answers 401 before a
    missing row's 404, and both before a bad query parameter's 422 (ReleasingRoute)."""

    __slots__ = ("_work", "_done", "_value")

    def __init__(self, work: Callable[[], object]) -> None:
        self._work, self._done, self._value = work, False, None

    def result(self) -> object:
        if not self._done:
            self._value, self._done = self._work(), True
        return self._value

    def __getattr__(self, name: str) -> object:
        # Only a route's parameters are resolved (ReleasingRoute): a dependency that takes
        # CurrentUser or a Visible* value would get this object, so say so instead of a bare
        # AttributeError deep in its code.
        raise TypeError(f"expected a resolved dependency value, got a Deferred (asked for .{name}): only "
                        "routes of a ReleasingRoute router may take CurrentUser or Visible* values")


DEFERRED = "moladis_deferred"  # request.state: the request's Deferred, in the order they were made


async def _defer(request: Request, work: Callable[[], T]) -> T:
    """A read's checks are left to the route's job (Deferred). A write's run as their own job
    first, as they did before round 6: under 200 concurrent uploads to 4 workers (tests/app/
    test_concurrency.py) one job per upload shed twice as many 503s as two jobs (96 against
    the 40 allowed, at load ~11; not explained yet), and only reads need the saving."""
    if request.method not in SAFE_METHODS:
        return await run_in_threadpool(work)
    deferred = Deferred(work)
    pending = getattr(request.state, DEFERRED, None)
    if pending is None:
        pending = []
        setattr(request.state, DEFERRED, pending)
    pending.append(deferred)
    return deferred  # type: ignore[return-value] - the route class gives the endpoint its result


def run_deferred(request: Request) -> None:
    """Run what the request's dependencies left for the route's job (their errors raised)."""
    for deferred in getattr(request.state, DEFERRED, ()):
        deferred.result()


def _current_user(request: Request, db: Session, bearer: str | None) -> User:
    with read_only(db):
        user = authenticate(request, db, bearer)
    release_connection(db)
    return user


async def get_current_user(request: Request, db: SessionDep, bearer: TokenDep) -> User:
    return await _defer(request, lambda: _current_user(request, db, bearer))


def release_connection(db: Session) -> None:
    """End the read transaction so the pooled connection goes back before the next dependency
    or the route runs. FastAPI runs each sync dependency and the route as separate thread-pool
    jobs; a connection held between them is held by no thread, and with more requests in
    flight than pooled connections, threads waiting for a connection can take every thread
    slot while the requests holding the connections wait for a slot (tests/app/
    test_concurrency.py, 200 uploads at once). Loaded rows stay usable (expire_on_commit=False)."""
    db.commit()


CurrentUser = Annotated[User, Depends(get_current_user)]


# The user id and role of each login's last request (by session id; this process's memory),
# so a read can send its authentication and access check as one statement (crud/access.py,
# visible_with_user). Only a guess: the statement finds the user afresh each time, and a wrong
# guess (a changed role) costs the second statement, never a wrong answer.
_LAST_SEEN: dict[str, tuple[int, str]] = {}
LAST_SEEN_KEPT = 4096


def _user_and_visible(request: Request, db: Session, bearer: str | None, model: type, row_id: object,
                      message: str) -> object:
    """authenticate, then the row of `model` the user may see, as one statement when this
    login's user id and role are known from its last request; the same answers as the two
    (401 for a token or session that is not live, before a 404 for a row not visible)."""
    if isinstance(row_id, int) and not 1 <= row_id <= MAX_DB_ID:  # names no row: 404, once authenticated
        authenticate(request, db, bearer)
        raise NotFoundError(message)
    if getattr(request.state, "moladis_user", None) is None:
        settings: Settings = request.app.state.settings
        claims = decode_access_token(request_token(request, bearer), secret_key=settings.secret_key)
        guess = _LAST_SEEN.get(claims.session_id) if claims is not None else None
        if guess is not None:
            user, row = access.visible_with_user(db, model=model, user_key=claims.user_key,
                                                 session_id=claims.session_id, now=utcnow(), guess=guess,
                                                 row_id=row_id, message=message)
            if user is None or not user.is_active:
                _LAST_SEEN.pop(claims.session_id, None)
                raise HTTPException(401, CREDENTIALS_ERROR, headers={"WWW-Authenticate": "Bearer"})
            request.state.moladis_user = user
            if row is not None:
                return row
        user = authenticate(request, db, bearer)
        if claims is not None:
            if len(_LAST_SEEN) >= LAST_SEEN_KEPT:
                _LAST_SEEN.clear()
            _LAST_SEEN[claims.session_id] = (user.id, str(user.role))
    return access.get_visible(db, model=model, user=request.state.moladis_user, row_id=row_id, message=message)


async def _visible(request: Request, db: Session, bearer: str | None, model: type, row_id: object,
                   message: str) -> object:
    """The user, then the row of `model` with `row_id` they may see: only reads
    (crud/fastsql.read_only: on PostgreSQL no BEGIN/COMMIT round trips), and the connection
    given back before the route. Run in the route's job (Deferred)."""
    def work() -> object:
        with read_only(db):
            row = _user_and_visible(request, db, bearer, model, row_id, message)
        release_connection(db)
        return row

    return await _defer(request, work)


async def visible_squad(squad_id: int, request: Request, db: SessionDep, bearer: TokenDep) -> Squad:
    return await _visible(request, db, bearer, Squad, squad_id, "Squad not found")


async def visible_athlete(athlete_id: int, request: Request, db: SessionDep, bearer: TokenDep) -> Athlete:
    return await _visible(request, db, bearer, Athlete, athlete_id,
                          "Athlete not found")


async def visible_session(session_id: int, request: Request, db: SessionDep, bearer: TokenDep) -> TrainingSession:
    return await _visible(request, db, bearer, TrainingSession, session_id,
                          "Session not found")


async def visible_device(device_id: int, request: Request, db: SessionDep, bearer: TokenDep) -> Device:
    return await _visible(request, db, bearer, Device, device_id, "Device not found")


async def visible_throw(throw_id: uuid.UUID, request: Request, db: SessionDep, bearer: TokenDep) -> Throw:
    return await _visible(request, db, bearer, Throw, throw_id, "Throw not found")


VisibleSquad = Annotated[Squad, Depends(visible_squad)]
VisibleAthlete = Annotated[Athlete, Depends(visible_athlete)]
VisibleSession = Annotated[TrainingSession, Depends(visible_session)]
VisibleDevice = Annotated[Device, Depends(visible_device)]
VisibleThrow = Annotated[Throw, Depends(visible_throw)]

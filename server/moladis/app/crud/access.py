"""Who sees and who changes what. Every route reaches rows through these functions, so the
ownership rules live here once:

- admin: everything;
- coach: the squads they coach, with those squads' athletes, sessions and throws; their devices;
- athlete: their own athlete record and throws, their squad and its sessions (read only); the
  squad comparison (teammates' names and statistics) only when the coach turns on the squad's
  `athletes_see_leaderboard`; devices belong to coaches (and admins), not athletes.

A row the user may not see is reported exactly like a missing one (404), so ids of other
people's data cannot be probed.
"""

from __future__ import annotations

import functools
import uuid
from typing import TypeVar

from sqlalchemy import BindParameter, ColumnElement, Select, bindparam, select, true
from sqlalchemy.orm import Session, class_mapper

from moladis.app.crud.errors import ForbiddenError, NotFoundError
from moladis.app.crud.fastsql import Prebuilt, attach, table_columns
from moladis.app.models import Athlete, Device, Role, Squad, Throw, TrainingSession, User

T = TypeVar("T")
# A user is given to the rules below by role and id; the id may be a bound parameter, so the
# statements of the access checks every request runs are built once per role (_visible_row).
UserId = int | BindParameter


def _squad_ids_of(role: str, user_id: UserId) -> Select | None:
    if role == Role.admin:
        return None
    if role == Role.coach:
        return select(Squad.id).where(Squad.coach_id == user_id)
    return select(Athlete.squad_id).where(Athlete.user_id == user_id)


def _squad_filter_of(role: str, user_id: UserId) -> ColumnElement[bool]:
    ids = _squad_ids_of(role, user_id)
    return true() if ids is None else Squad.id.in_(ids)


def _athlete_filter_of(role: str, user_id: UserId) -> ColumnElement[bool]:
    if role == Role.admin:
        return true()
    if role == Role.coach:
        return Athlete.squad_id.in_(select(Squad.id).where(Squad.coach_id == user_id))
    return Athlete.user_id == user_id


def _throw_filter_of(role: str, user_id: UserId) -> ColumnElement[bool]:
    if role == Role.admin:
        return true()
    return Throw.athlete_id.in_(select(Athlete.id).where(_athlete_filter_of(role, user_id)))


def _session_filter_of(role: str, user_id: UserId) -> ColumnElement[bool]:
    ids = _squad_ids_of(role, user_id)
    return true() if ids is None else TrainingSession.squad_id.in_(ids)


def _device_filter_of(role: str, user_id: UserId) -> ColumnElement[bool]:
    return true() if role == Role.admin else Device.owner_id == user_id


def visible_squad_ids(user: User) -> Select | None:
    """A subquery of squad ids the user may see, or None for 'all' (admin)."""
    return _squad_ids_of(user.role, user.id)


def squad_filter(user: User) -> ColumnElement[bool]:
    return _squad_filter_of(user.role, user.id)


def athlete_filter(user: User) -> ColumnElement[bool]:
    return _athlete_filter_of(user.role, user.id)


def visible_athlete_ids(user: User) -> Select | None:
    if user.role == Role.admin:
        return None
    return select(Athlete.id).where(athlete_filter(user))


def throw_filter(user: User) -> ColumnElement[bool]:
    return _throw_filter_of(user.role, user.id)


def session_filter(user: User) -> ColumnElement[bool]:
    return _session_filter_of(user.role, user.id)


def device_filter(user: User) -> ColumnElement[bool]:
    return _device_filter_of(user.role, user.id)


ROW_FILTERS = {Squad: _squad_filter_of, Athlete: _athlete_filter_of, TrainingSession: _session_filter_of,
               Device: _device_filter_of, Throw: _throw_filter_of}


@functools.lru_cache(maxsize=None)
def _visible_row(model: type, role: str) -> Prebuilt:
    """The row of `model` with id :row_id if the user :user_id of `role` may see it: the same
    rules as above, one statement built once (crud/fastsql.py; every request runs one)."""
    return Prebuilt(select(*table_columns(model)).where(
        model.id == bindparam("row_id"), ROW_FILTERS[model](role, bindparam("user_id"))).limit(1))


@functools.lru_cache(maxsize=None)
def _user_and_row(model: type, role: str) -> tuple[Prebuilt, int]:
    """The token's live user (crud/logins.py) and, in the same statement, the row of `model`
    with id :row_id if the user :user_id of `role` may see it (NULLs if not): a read's
    authentication and access check in one statement instead of two (issue 25 round 9). The
    row part is right only if the user the statement finds IS :user_id with `role`; the caller
    checks that on the row it gets back (visible_with_user). Also the number of user columns."""
    from moladis.app.crud.logins import live_user_select

    user_columns = table_columns(User)
    row = _visible_row(model, role).statement.subquery("visible")
    columns = [c.label(f"u_{c.key}") for c in user_columns] + [row.c[c.key].label(f"r_{c.key}")
                                                              for c in table_columns(model)]
    statement = live_user_select(*columns).outerjoin(row, true())
    return Prebuilt(statement), len(user_columns)


def visible_with_user(db: Session, *, model: type, user_key: str, session_id: str, now: object,
                      guess: tuple[int, str], row_id: object, message: str) -> tuple[User | None, object]:
    """The token's user (None: no live session) and the row of `model` it may see, in one
    statement, for the user id and role the caller expects (`guess`, from this token's last
    request). Nothing is taken on trust: if the user found is not `guess` (its role changed),
    the row is looked up again for the user as found, the two-statement way. Raises
    NotFoundError(message) for a row the user may not see."""
    statement, n_user = _user_and_row(model, guess[1])
    rows = statement.rows(db.connection(), user_key=user_key, session_id=session_id, now=now, row_id=row_id,
                          user_id=guess[0])
    if not rows:
        return None, None
    found = rows[0]
    user_keys = tuple(c.key for c in table_columns(User))
    user = attach(db, User, user_keys, found[:n_user])
    if (user.id, str(user.role)) != guess or not user.is_active:
        return user, None  # the caller checks is_active, then asks _one for the user as found
    if found[n_user + _key_index(model)] is None:  # the LEFT JOIN found no visible row
        raise NotFoundError(message)
    return user, attach(db, model, tuple(c.key for c in table_columns(model)), found[n_user:])


@functools.lru_cache(maxsize=None)
def _key_index(model: type) -> int:
    keys = [c.key for c in table_columns(model)]
    return keys.index(class_mapper(model).primary_key[0].key)


def _one(db: Session, model: type, user: User, row_id: object, message: str):  # noqa: ANN202
    statement, values = visible_read(model, user=user, row_id=row_id)
    return visible_from(db, model, statement, statement.rows(db.connection(), **values), message)


def visible_read(model: type, *, user: User, row_id: object) -> tuple[Prebuilt, dict]:
    """_one's read as (statement, values), to send together with others (fastsql.rows_together:
    an upload's id check and its athlete, one round trip on PostgreSQL; issue 25 round 11)."""
    return _visible_row(model, str(user.role)), {"row_id": row_id, "user_id": user.id}


def visible_from(db: Session, model: type, statement: Prebuilt, rows: list[tuple], message: str):  # noqa: ANN201
    """The row visible_read's statement returned, attached (NotFoundError(message) if none)."""
    if not rows:
        raise NotFoundError(message)
    return attach(db, model, statement.columns, rows[0])


def get_visible(db: Session, *, model: type, user: User, row_id: object, message: str):  # noqa: ANN201
    return _one(db, model, user, row_id, message)


def get_squad(db: Session, *, user: User, squad_id: int) -> Squad:
    return _one(db, Squad, user, squad_id, "Squad not found")


def get_athlete(db: Session, *, user: User, athlete_id: int) -> Athlete:
    return _one(db, Athlete, user, athlete_id, "Athlete not found")


def get_session(db: Session, *, user: User, session_id: int) -> TrainingSession:
    return _one(db, TrainingSession, user, session_id, "Session not found")


def get_device(db: Session, *, user: User, device_id: int) -> Device:
    return _one(db, Device, user, device_id, "Device not found")


def get_throw(db: Session, *, user: User, throw_id: uuid.UUID) -> Throw:
    return _one(db, Throw, user, throw_id, "Throw not found")


def can_manage_squad(user: User, squad: Squad) -> bool:
    return user.role == Role.admin or (user.role == Role.coach and squad.coach_id == user.id)


def require_squad_manager(user: User, squad: Squad) -> None:
    if not can_manage_squad(user, squad):
        raise ForbiddenError("Only the squad's coach or an admin can change this")


def require_squad_stats_reader(user: User, squad: Squad) -> None:
    """The squad comparison shows every athlete's name and statistics: the coach's (and admin's)
    view, and the athletes' only when the coach shares it (issue 12, row 14)."""
    if user.role == Role.athlete and not squad.athletes_see_leaderboard:
        raise ForbiddenError("The squad's coach has not shared the squad comparison with athletes")


def require_athlete_manager(db: Session, user: User, athlete: Athlete) -> None:
    require_squad_manager(user, db.get(Squad, athlete.squad_id))


def require_device_owner(user: User, device: Device) -> None:
    if user.role != Role.admin and device.owner_id != user.id:
        raise ForbiddenError("Only the device's owner or an admin can change this")


def require_role(user: User, *roles: Role) -> None:
    if user.role not in roles:
        names = " or ".join(r.value for r in roles)
        raise ForbiddenError(f"This needs the {names} role")

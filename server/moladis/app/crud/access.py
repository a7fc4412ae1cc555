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
from sqlalchemy.orm import Session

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


def _one(db: Session, model: type, user: User, row_id: object, message: str):  # noqa: ANN202
    statement = _visible_row(model, str(user.role))
    rows = statement.rows(db.connection(), row_id=row_id, user_id=user.id)
    if not rows:
        raise NotFoundError(message)
    return attach(db, model, statement.columns, rows[0])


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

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

import uuid
from typing import TypeVar

from sqlalchemy import ColumnElement, Select, select, true
from sqlalchemy.orm import Session

from moladis.app.crud.errors import ForbiddenError, NotFoundError
from moladis.app.models import Athlete, Device, Role, Squad, Throw, TrainingSession, User

T = TypeVar("T")


def visible_squad_ids(user: User) -> Select | None:
    """A subquery of squad ids the user may see, or None for 'all' (admin)."""
    if user.role == Role.admin:
        return None
    if user.role == Role.coach:
        return select(Squad.id).where(Squad.coach_id == user.id)
    return select(Athlete.squad_id).where(Athlete.user_id == user.id)


def squad_filter(user: User) -> ColumnElement[bool]:
    ids = visible_squad_ids(user)
    return true() if ids is None else Squad.id.in_(ids)


def athlete_filter(user: User) -> ColumnElement[bool]:
    if user.role == Role.admin:
        return true()
    if user.role == Role.coach:
        return Athlete.squad_id.in_(select(Squad.id).where(Squad.coach_id == user.id))
    return Athlete.user_id == user.id


def visible_athlete_ids(user: User) -> Select | None:
    if user.role == Role.admin:
        return None
    return select(Athlete.id).where(athlete_filter(user))


def throw_filter(user: User) -> ColumnElement[bool]:
    ids = visible_athlete_ids(user)
    return true() if ids is None else Throw.athlete_id.in_(ids)


def session_filter(user: User) -> ColumnElement[bool]:
    ids = visible_squad_ids(user)
    return true() if ids is None else TrainingSession.squad_id.in_(ids)


def device_filter(user: User) -> ColumnElement[bool]:
    return true() if user.role == Role.admin else Device.owner_id == user.id


def _one(db: Session, stmt: Select, message: str):  # noqa: ANN202
    row = db.scalars(stmt).first()
    if row is None:
        raise NotFoundError(message)
    return row


def get_squad(db: Session, *, user: User, squad_id: int) -> Squad:
    return _one(db, select(Squad).where(Squad.id == squad_id, squad_filter(user)), "Squad not found")


def get_athlete(db: Session, *, user: User, athlete_id: int) -> Athlete:
    return _one(db, select(Athlete).where(Athlete.id == athlete_id, athlete_filter(user)), "Athlete not found")


def get_session(db: Session, *, user: User, session_id: int) -> TrainingSession:
    stmt = select(TrainingSession).where(TrainingSession.id == session_id, session_filter(user))
    return _one(db, stmt, "Session not found")


def get_device(db: Session, *, user: User, device_id: int) -> Device:
    return _one(db, select(Device).where(Device.id == device_id, device_filter(user)), "Device not found")


def get_throw(db: Session, *, user: User, throw_id: uuid.UUID) -> Throw:
    return _one(db, select(Throw).where(Throw.id == throw_id, throw_filter(user)), "Throw not found")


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

"""Squads, athletes and training sessions."""

from __future__ import annotations

from sqlalchemy import select
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from moladis.app import schemas
from moladis.app.crud import access
from moladis.app.crud.errors import ConflictError, InvalidError, NotFoundError
from moladis.app.models import Athlete, Role, Squad, TrainingSession, User


# --- squads ----------------------------------------------------------------------------------
def list_squads(db: Session, *, user: User) -> list[Squad]:
    return list(db.scalars(select(Squad).where(access.squad_filter(user)).order_by(Squad.id)))


def create_squad(db: Session, *, user: User, data: schemas.SquadCreate) -> Squad:
    access.require_role(user, Role.coach, Role.admin)
    coach_id = user.id
    if data.coach_id is not None and not (user.role == Role.coach and data.coach_id == user.id):
        access.require_role(user, Role.admin)
        coach = db.get(User, data.coach_id)
        if coach is None or coach.role != Role.coach:
            raise InvalidError(f"coach_id {data.coach_id} is not a coach")
        coach_id = coach.id
    squad = Squad(name=data.name, coach_id=coach_id)
    db.add(squad)
    db.commit()
    return squad


def update_squad(db: Session, *, user: User, squad: Squad, data: schemas.SquadUpdate) -> Squad:
    access.require_squad_manager(user, squad)
    if data.name is not None:
        squad.name = data.name
    db.commit()
    return squad


def delete_squad(db: Session, *, user: User, squad: Squad) -> None:
    access.require_squad_manager(user, squad)
    db.delete(squad)
    db.commit()


# --- athletes --------------------------------------------------------------------------------
def list_athletes(db: Session, *, user: User, squad_id: int | None = None) -> list[Athlete]:
    stmt = select(Athlete).where(access.athlete_filter(user)).order_by(Athlete.id)
    if squad_id is not None:
        stmt = stmt.where(Athlete.squad_id == squad_id)
    return list(db.scalars(stmt))


def _check_user_link(db: Session, user_id: int | None) -> None:
    if user_id is None:
        return
    linked = db.get(User, user_id)
    if linked is None or linked.role != Role.athlete:
        raise InvalidError(f"user_id {user_id} is not an athlete login")


def create_athlete(db: Session, *, user: User, data: schemas.AthleteCreate) -> Athlete:
    try:
        squad = access.get_squad(db, user=user, squad_id=data.squad_id)
    except NotFoundError:
        raise InvalidError(f"squad_id {data.squad_id} is not a squad you can see") from None
    access.require_squad_manager(user, squad)
    _check_user_link(db, data.user_id)
    athlete = Athlete(squad_id=squad.id, name=data.name, birth_year=data.birth_year, user_id=data.user_id,
                      standing_wrist_height_m=data.standing_wrist_height_m)
    db.add(athlete)
    _commit_unique(db, "That login is already linked to another athlete")
    return athlete


def update_athlete(db: Session, *, user: User, athlete: Athlete, data: schemas.AthleteUpdate) -> Athlete:
    access.require_athlete_manager(db, user, athlete)
    fields = data.model_dump(exclude_unset=True)
    if "squad_id" in fields and fields["squad_id"] != athlete.squad_id:
        try:
            target = access.get_squad(db, user=user, squad_id=fields["squad_id"])
        except NotFoundError:
            raise InvalidError(f"squad_id {fields['squad_id']} is not a squad you can see") from None
        access.require_squad_manager(user, target)
    if "user_id" in fields:
        _check_user_link(db, fields["user_id"])
    for name, value in fields.items():
        setattr(athlete, name, value)
    _commit_unique(db, "That login is already linked to another athlete")
    db.refresh(athlete)
    return athlete


def delete_athlete(db: Session, *, user: User, athlete: Athlete) -> None:
    access.require_athlete_manager(db, user, athlete)
    db.delete(athlete)
    db.commit()


def _commit_unique(db: Session, message: str) -> None:
    try:
        db.commit()
    except IntegrityError:
        db.rollback()
        raise ConflictError(message) from None


# --- training sessions -----------------------------------------------------------------------
def list_sessions(db: Session, *, user: User, squad_id: int | None = None) -> list[TrainingSession]:
    stmt = select(TrainingSession).where(access.session_filter(user))
    if squad_id is not None:
        stmt = stmt.where(TrainingSession.squad_id == squad_id)
    return list(db.scalars(stmt.order_by(TrainingSession.date.desc(), TrainingSession.id.desc())))


def create_session(db: Session, *, user: User, data: schemas.SessionCreate) -> TrainingSession:
    try:
        squad = access.get_squad(db, user=user, squad_id=data.squad_id)
    except NotFoundError:
        raise InvalidError(f"squad_id {data.squad_id} is not a squad you can see") from None
    access.require_squad_manager(user, squad)
    row = TrainingSession(squad_id=squad.id, date=data.date, place=data.place, notes=data.notes)
    db.add(row)
    db.commit()
    return row


def update_session(
    db: Session, *, user: User, session: TrainingSession, data: schemas.SessionUpdate
) -> TrainingSession:
    access.require_squad_manager(user, db.get(Squad, session.squad_id))
    for name, value in data.model_dump(exclude_unset=True).items():
        if value is not None:
            setattr(session, name, value)
    db.commit()
    return session


def delete_session(db: Session, *, user: User, session: TrainingSession) -> None:
    access.require_squad_manager(user, db.get(Squad, session.squad_id))
    db.delete(session)
    db.commit()

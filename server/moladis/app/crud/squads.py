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
    squad = Squad(name=data.name, coach_id=coach_id, athletes_see_leaderboard=data.athletes_see_leaderboard)
    db.add(squad)
    db.commit()
    return squad


def update_squad(db: Session, *, user: User, squad: Squad, data: schemas.SquadUpdate) -> Squad:
    access.require_squad_manager(user, squad)
    if data.name is not None:
        squad.name = data.name
    if data.athletes_see_leaderboard is not None:
        squad.athletes_see_leaderboard = data.athletes_see_leaderboard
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


def _check_user_link(db: Session, user: User, user_id: int | None, athlete: Athlete | None = None) -> None:
    """A coach links an unlinked athlete login that no other coach created (their own, or one the
    operator made with `moladis users create` or an admin through the API), or one already linked
    to an athlete of theirs; never another coach's (issue 12, row 6). Admins link any athlete
    login. Every refusal has the same words, so logins cannot be probed."""
    if user_id is None:
        return
    linked = db.get(User, user_id)
    refused = InvalidError(f"user_id {user_id} is not an athlete login you can link")
    if linked is None or linked.role != Role.athlete:
        raise refused
    if user.role == Role.admin:
        return
    holder = db.scalars(select(Athlete).where(Athlete.user_id == linked.id)).first()
    if holder is not None:
        if athlete is not None and holder.id == athlete.id:
            return  # unchanged
        if holder.squad_id not in set(db.scalars(select(Squad.id).where(Squad.coach_id == user.id))):
            raise refused
        return  # moving it between the coach's own athletes (the unique link decides)
    if linked.created_by_id not in (None, user.id):
        creator = db.get(User, linked.created_by_id)
        if creator is not None and creator.role == Role.coach:
            raise refused  # another coach's login


def create_athlete(db: Session, *, user: User, data: schemas.AthleteCreate) -> Athlete:
    try:
        squad = access.get_squad(db, user=user, squad_id=data.squad_id)
    except NotFoundError:
        raise InvalidError(f"squad_id {data.squad_id} is not a squad you can see") from None
    access.require_squad_manager(user, squad)
    _check_user_link(db, user, data.user_id)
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
        _check_user_link(db, user, fields["user_id"], athlete)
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

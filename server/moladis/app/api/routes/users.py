from __future__ import annotations

from fastapi import APIRouter
from sqlalchemy import select

from moladis.app import schemas
from moladis.app.api.deps import MAX_DB_ID, CurrentUser, SessionDep
from moladis.app.api.release import ReleasingRoute
from moladis.app.crud import access
from moladis.app.crud.errors import ConflictError, ForbiddenError, InvalidError, NotFoundError
from moladis.app.crud import users as crud
from moladis.app.models import Role, User

router = APIRouter(route_class=ReleasingRoute, prefix="/users", tags=["users"])


def _public(db, user: User) -> schemas.UserPublic:  # noqa: ANN001
    out = schemas.UserPublic.model_validate(user)
    out.athlete_id = crud.linked_athlete_id(db, user=user)
    return out


@router.get("/me")
def read_me(user: CurrentUser, db: SessionDep) -> schemas.UserPublic:
    return _public(db, user)


@router.get("")
def list_users(user: CurrentUser, db: SessionDep) -> list[schemas.UserPublic]:
    access.require_role(user, Role.admin)
    return [_public(db, u) for u in db.scalars(select(User).order_by(User.id))]


ACCEPTED = "If this email has no account yet, a login was created for it"


@router.post("", status_code=202)
def create_user(data: schemas.UserCreate, user: CurrentUser, db: SessionDep) -> schemas.UserCreateAccepted:
    """Admins create any login; coaches create athlete logins, linked to an athlete of theirs
    with `athlete_id`. The answer is the same whether or not the email already had an account
    (issue 24, row 9: 409 against 201 told any coach who has one); an existing account is left
    as it is. Admins see every login in GET /api/users."""
    access.require_role(user, Role.admin, Role.coach)
    if user.role == Role.coach and data.role != Role.athlete:
        raise ForbiddenError("Coaches can only create athlete logins")
    athlete = None
    if data.athlete_id is not None:  # checked first: its errors must not depend on the email
        athlete = access.get_athlete(db, user=user, athlete_id=data.athlete_id)
        access.require_athlete_manager(db, user, athlete)
        if data.role != Role.athlete:
            raise InvalidError("Only an athlete login can be linked to an athlete")
        if athlete.user_id is not None:
            raise ConflictError("That athlete is already linked to a login")
    try:
        created = crud.create_user(db, email=data.email, password=data.password, role=data.role,
                                   full_name=data.full_name, created_by=user)
    except ConflictError:
        db.rollback()
        return schemas.UserCreateAccepted(detail=ACCEPTED)
    if athlete is not None:
        athlete.user_id = created.id
    db.commit()
    return schemas.UserCreateAccepted(detail=ACCEPTED)


@router.patch("/{user_id}")
def update_user(user_id: int, data: schemas.UserUpdate, user: CurrentUser, db: SessionDep) -> schemas.UserPublic:
    """Admins only. Deactivating a login ends its tokens at once (even if activated again)."""
    access.require_role(user, Role.admin)
    target = db.get(User, user_id) if 1 <= user_id <= MAX_DB_ID else None
    if target is None:
        raise NotFoundError("User not found")
    if data.full_name is not None:
        target.full_name = data.full_name
    if data.is_active is not None:
        crud.set_active(db, user=target, active=data.is_active)
    db.commit()
    return _public(db, target)

from __future__ import annotations

from fastapi import APIRouter, Response

from moladis.app import schemas
from moladis.app.api.deps import CurrentUser, QueryId, SessionDep, VisibleSession
from moladis.app.api.release import ReleasingRoute
from moladis.app.crud import squads as crud

router = APIRouter(route_class=ReleasingRoute, prefix="/sessions", tags=["sessions"])


@router.get("")
def list_sessions(user: CurrentUser, db: SessionDep, squad_id: QueryId = None) -> list[schemas.SessionPublic]:
    return crud.list_sessions(db, user=user, squad_id=squad_id)


@router.post("", status_code=201)
def create_session(data: schemas.SessionCreate, user: CurrentUser, db: SessionDep) -> schemas.SessionPublic:
    return crud.create_session(db, user=user, data=data)


@router.get("/{session_id}")
def read_session(session: VisibleSession) -> schemas.SessionPublic:
    return session


@router.patch("/{session_id}")
def update_session(
    session: VisibleSession, data: schemas.SessionUpdate, user: CurrentUser, db: SessionDep
) -> schemas.SessionPublic:
    return crud.update_session(db, user=user, session=session, data=data)


@router.delete("/{session_id}", status_code=204)
def delete_session(session: VisibleSession, user: CurrentUser, db: SessionDep) -> Response:
    crud.delete_session(db, user=user, session=session)
    return Response(status_code=204)

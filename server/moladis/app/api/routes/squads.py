from __future__ import annotations

import datetime as dt

from fastapi import APIRouter, Query, Response

from moladis.app import schemas
from moladis.app.api.deps import CurrentUser, SessionDep, VisibleSquad
from moladis.app.api.responses import PrebuiltJSON
from moladis.app.api.release import ReleasingRoute
from moladis.app.crud import access
from moladis.app.crud import squads as crud
from moladis.app.crud.stats import squad_comparison

router = APIRouter(route_class=ReleasingRoute, prefix="/squads", tags=["squads"])


@router.get("")
def list_squads(user: CurrentUser, db: SessionDep) -> list[schemas.SquadPublic]:
    return crud.list_squads(db, user=user)


@router.post("", status_code=201)
def create_squad(data: schemas.SquadCreate, user: CurrentUser, db: SessionDep) -> schemas.SquadPublic:
    return crud.create_squad(db, user=user, data=data)


@router.get("/{squad_id}")
def read_squad(squad: VisibleSquad) -> schemas.SquadPublic:
    return squad


@router.patch("/{squad_id}")
def update_squad(
    squad: VisibleSquad, data: schemas.SquadUpdate, user: CurrentUser, db: SessionDep
) -> schemas.SquadPublic:
    return crud.update_squad(db, user=user, squad=squad, data=data)


@router.delete("/{squad_id}", status_code=204)
def delete_squad(squad: VisibleSquad, user: CurrentUser, db: SessionDep) -> Response:
    crud.delete_squad(db, user=user, squad=squad)
    return Response(status_code=204)


@router.get("/{squad_id}/comparison", response_model=schemas.SquadComparison, response_class=PrebuiltJSON)
def compare_squad(
    squad: VisibleSquad,
    user: CurrentUser,
    db: SessionDep,
    date_from: dt.date | None = None,
    date_to: dt.date | None = None,
    implement_kg: float | None = None,
    measured_only: bool = Query(default=False, description="only throws whose peak was measured, not reconstructed "
                                "(nothing clipped, or the high-g add-on measured through the clip)"),
) -> PrebuiltJSON:
    """Each athlete's peak-speed distribution, best, trend slope, and a leaderboard by best.
    Athletes of the squad read it only when its coach turned on `athletes_see_leaderboard`."""
    access.require_squad_stats_reader(user, squad)
    return PrebuiltJSON(
        squad_comparison(db, squad_id=squad.id, date_from=date_from, date_to=date_to, implement_kg=implement_kg,
                         measured_only=measured_only)
    )

from __future__ import annotations

import datetime as dt

from fastapi import APIRouter, Query, Response

from moladis.app import schemas
from moladis.app.api.deps import CurrentUser, QueryId, SessionDep, VisibleAthlete
from moladis.app.api.responses import PrebuiltJSON
from moladis.app.api.release import ReleasingRoute
from moladis.app.crud import squads as crud
from moladis.app.crud.stats import TREND_THROWS, athlete_trends

router = APIRouter(route_class=ReleasingRoute, prefix="/athletes", tags=["athletes"])


@router.get("")
def list_athletes(user: CurrentUser, db: SessionDep, squad_id: QueryId = None) -> list[schemas.AthletePublic]:
    return crud.list_athletes(db, user=user, squad_id=squad_id)


@router.post("", status_code=201)
def create_athlete(data: schemas.AthleteCreate, user: CurrentUser, db: SessionDep) -> schemas.AthletePublic:
    return crud.create_athlete(db, user=user, data=data)


@router.get("/{athlete_id}")
def read_athlete(athlete: VisibleAthlete) -> schemas.AthletePublic:
    return athlete


@router.patch("/{athlete_id}")
def update_athlete(
    athlete: VisibleAthlete, data: schemas.AthleteUpdate, user: CurrentUser, db: SessionDep
) -> schemas.AthletePublic:
    return crud.update_athlete(db, user=user, athlete=athlete, data=data)


@router.delete("/{athlete_id}", status_code=204)
def delete_athlete(athlete: VisibleAthlete, user: CurrentUser, db: SessionDep) -> Response:
    crud.delete_athlete(db, user=user, athlete=athlete)
    return Response(status_code=204)


@router.get("/{athlete_id}/trends", response_model=schemas.AthleteTrends, response_class=PrebuiltJSON)
def read_trends(
    athlete: VisibleAthlete,
    db: SessionDep,
    date_from: dt.date | None = None,
    date_to: dt.date | None = None,
    implement_kg: float | None = None,
    rolling_n: int = Query(default=10, ge=1, le=1000),
    max_throws: int = Query(default=TREND_THROWS, ge=1, le=5000, description="how many of the latest throws "
                            "per_throw lists (count, per_day and by_implement cover them all)"),
    measured_only: bool = Query(default=False, description="only throws whose peak was measured, not reconstructed "
                                "(nothing clipped, or the high-g add-on measured through the clip)"),
) -> PrebuiltJSON:
    """Peak speed per throw and per day, personal best, rolling best of the last N throws, by
    implement mass."""
    return PrebuiltJSON(athlete_trends(
        db, athlete=athlete, rolling_n=rolling_n, date_from=date_from, date_to=date_to, implement_kg=implement_kg,
        measured_only=measured_only, max_throws=max_throws,
    ))

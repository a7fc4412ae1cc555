from __future__ import annotations

import datetime as dt

import numpy as np
from fastapi import APIRouter, Query, Response

from moladis.app import schemas
from moladis.app.api.deps import MAX_DB_ID, CurrentUser, QueryId, SessionDep, SettingsDep, VisibleThrow
from moladis.app.api.release import ReleasingRoute
from moladis.app.api.routes.media import MediaStoreDep
from moladis.app.crud import access
from moladis.app.crud import media
from moladis.app.crud import throws as crud
from moladis.app.models import Athlete, Role, Throw
from moladis.kinematics import FLAG_MESSAGES, PIPELINE_VERSION

router = APIRouter(route_class=ReleasingRoute, prefix="/throws", tags=["throws"])

UPLOAD_RESPONSES = {
    200: {"model": schemas.ThrowPublic, "description": "Already stored (same id): the stored throw"},
    409: {"model": schemas.ErrorPublic, "description": "The id is taken by a different capture"},
    413: {"model": schemas.ErrorPublic, "description": "Larger than MOLADIS_MAX_UPLOAD_BYTES"},
    422: {
        "model": schemas.ErrorPublic,
        "description": "The capture log did not decode (codec error code and byte offset), or a field is invalid",
        "content": {"application/json": {"example": {
            "detail": "Capture log rejected: ...", "code": "crc_mismatch", "offset": 1234}}},
    }
}


@router.post("", status_code=201, responses=UPLOAD_RESPONSES, response_model=schemas.ThrowPublic)
def upload_throw(payload: schemas.ThrowCreate, user: CurrentUser, db: SessionDep, settings: SettingsDep) -> Response:
    """Decode, check, process and store a capture. The same `id` again returns the stored throw
    with 200 instead of 201, and stores nothing."""
    throw, created = crud.create_throw(db, user=user, payload=payload, secret_key=settings.secret_key)
    # The answer's JSON written here, in the route's job: returning the model, FastAPI validates
    # it once more in a thread-pool job of its own (a status chosen per call needs its Response
    # dependency, which keeps ReleasingRoute from writing the JSON itself): one hop per upload.
    return Response(schemas.ThrowPublic.model_validate(throw).model_dump_json(),
                    status_code=201 if created else 200, media_type="application/json")


@router.get("")
def list_throws(
    user: CurrentUser,
    db: SessionDep,
    athlete_id: QueryId = None,
    session_id: QueryId = None,
    squad_id: QueryId = None,
    date_from: dt.date | None = None,
    date_to: dt.date | None = None,
    implement_kg: float | None = None,
    simulated: bool | None = Query(default=None, description="true: only the simulated device's throws; false: only real ones"),
    limit: int = Query(default=100, ge=1, le=1000),
    offset: int = Query(default=0, ge=0, le=MAX_DB_ID),
) -> list[schemas.ThrowPublic]:
    """Newest first."""
    stmt = crud.throws_query(
        user=user, athlete_id=athlete_id, session_id=session_id, squad_id=squad_id,
        date_from=date_from, date_to=date_to, implement_kg=implement_kg, simulated=simulated,
    )
    return list(db.scalars(stmt.order_by(Throw.captured_at.desc(), Throw.id).limit(limit).offset(offset)))


def _arrays(arr: np.ndarray, max_points: int) -> schemas.TrajectoryArrays:
    if max_points and len(arr) > max_points:
        arr = arr[np.linspace(0, len(arr) - 1, max_points).round().astype(int)]
    cols = arr.astype(np.float64).T
    return schemas.TrajectoryArrays(
        **{name: [round(v, 6) for v in col.tolist()] for name, col in zip(crud.TRAJ_COLUMNS, cols, strict=True)}
    )


@router.get("/{throw_id}")
def read_throw(
    throw: VisibleThrow, db: SessionDep, max_points: int = Query(default=0, ge=0, le=100000)
) -> schemas.ThrowDetail:
    """The throw with the server's trajectory and speed arrays (and the device's own, if it sent
    one). `max_points` > 0 thins the arrays evenly for a quick first draw."""
    data = crud.get_data(db, throw=throw)
    device = crud.device_arrays(data)
    return schemas.ThrowDetail(
        **schemas.ThrowPublic.model_validate(throw).model_dump(),
        flag_messages=[
            schemas.FlagPublic(code=f, message=FLAG_MESSAGES.get(f, f).format(clipped_ms=throw.clipped_ms))
            for f in throw.flags
        ],
        server_trajectory=_arrays(crud.server_arrays(data), max_points),
        device_trajectory=_arrays(device, max_points) if device is not None else None,
    )


@router.patch("/{throw_id}")
def update_throw(
    throw: VisibleThrow, data: schemas.ThrowUpdate, user: CurrentUser, db: SessionDep
) -> schemas.ThrowPublic:
    return crud.update_throw(db, user=user, throw=throw, data=data)


@router.delete("/{throw_id}", status_code=204)
def delete_throw(throw: VisibleThrow, user: CurrentUser, db: SessionDep, store: MediaStoreDep) -> Response:
    video_key = media.video_key_for_delete(db, throw_id=throw.id)  # issue 21: the clip goes with it
    crud.delete_throw(db, user=user, throw=throw)
    media.delete_stored(store, video_key)
    return Response(status_code=204)


@router.post("/bulk-delete")
def bulk_delete_throws(body: schemas.BulkDelete, user: CurrentUser, db: SessionDep) -> schemas.BulkDeleteResult:
    """Delete the listed throws (a coach cleaning simulated or mislabelled ones): all, or none
    when one of them is not the caller's to delete."""
    return schemas.BulkDeleteResult(deleted=crud.delete_throws(db, user=user, throw_ids=body.throw_ids))


@router.post("/{throw_id}/reprocess")
def reprocess_throw(throw: VisibleThrow, user: CurrentUser, db: SessionDep) -> schemas.ThrowPublic:
    """Recompute from the stored raw samples with the current pipeline."""
    access.require_athlete_manager(db, user, db.get(Athlete, throw.athlete_id))
    return crud.reprocess_throw(db, throw=throw)


@router.post("/reprocess", responses={409: {"model": schemas.ErrorPublic, "description": "A run is already going"}})
def reprocess_all(user: CurrentUser, db: SessionDep, only_outdated: bool = True) -> schemas.ReprocessResult:
    """Recompute every throw the user manages (by default only those made by an older pipeline);
    `failed` names each throw that could not be, and why. One run at a time."""
    access.require_role(user, Role.coach, Role.admin)
    count, failed = crud.reprocess_all(db, user=user, only_outdated=only_outdated)
    return schemas.ReprocessResult(
        reprocessed=count, pipeline_version=PIPELINE_VERSION,
        failed=[schemas.ReprocessFailure(throw_id=f.throw_id, code=f.code, detail=f.detail) for f in failed])

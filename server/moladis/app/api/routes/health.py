from __future__ import annotations

from fastapi import APIRouter, HTTPException
from sqlalchemy import text

from moladis.app import schemas
from moladis.app.api.deps import SessionDep, SettingsDep
from moladis.app.api.release import ReleasingRoute
from moladis.app.core.db import RETRY_AFTER_S, UNAVAILABLE_DETAIL

router = APIRouter(route_class=ReleasingRoute, tags=["health"])


def _pipeline_version() -> str:
    try:
        from moladis.kinematics import PIPELINE_VERSION
    except ImportError:
        return "unavailable"
    return PIPELINE_VERSION


@router.get("/health", responses={503: {"model": schemas.ErrorPublic, "description": "Database unreachable"}})
def health(db: SessionDep, settings: SettingsDep) -> schemas.Health:
    try:
        db.execute(text("SELECT 1"))
    except Exception:  # noqa: BLE001 - any failure means unhealthy; details go to the log only
        raise HTTPException(503, UNAVAILABLE_DETAIL, headers={"Retry-After": str(RETRY_AFTER_S)}) from None
    from moladis.app import __version__

    return schemas.Health(
        status="ok",
        database="sqlite" if settings.is_sqlite else "postgresql",
        pipeline_version=_pipeline_version(),
        version=__version__,
    )

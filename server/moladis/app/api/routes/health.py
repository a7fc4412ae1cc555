"""/api/health answers from the event loop and checks the database on a connection and a
thread of its own: with every worker thread waiting on a stuck database it still answers, and
says whether the database does (issue 24, row 3)."""

from __future__ import annotations

import asyncio
import weakref

import anyio
from fastapi import APIRouter, HTTPException, Request
from sqlalchemy import text

from moladis.app import schemas
from moladis.app.core.db import RETRY_AFTER_S, UNAVAILABLE_DETAIL

# Not the releasing route class: this route is async on purpose and takes no pooled session.
router = APIRouter(tags=["health"])

# The longest the check waits for the database before answering 503 (below the proxy's health
# check timeout of 3-5 s in docker-compose.yml).
HEALTH_DB_BUDGET_S = 2.0
# Two threads of its own per event loop, never the worker pool's (a health flood waits here).
_limiters: weakref.WeakKeyDictionary[asyncio.AbstractEventLoop, anyio.CapacityLimiter] = weakref.WeakKeyDictionary()


def _pipeline_version() -> str:
    try:
        from moladis.kinematics import PIPELINE_VERSION
    except ImportError:
        return "unavailable"
    return PIPELINE_VERSION


def _check(engine) -> None:  # noqa: ANN001
    with engine.connect() as conn:
        conn.execute(text("SELECT 1"))


@router.get("/health", responses={503: {"model": schemas.ErrorPublic, "description": "Database unreachable"}})
async def health(request: Request) -> schemas.Health:
    limiter = _limiters.setdefault(asyncio.get_running_loop(), anyio.CapacityLimiter(2))
    settings = request.app.state.settings
    try:
        with anyio.fail_after(HEALTH_DB_BUDGET_S):
            await anyio.to_thread.run_sync(_check, request.app.state.probe_engine, limiter=limiter,
                                           abandon_on_cancel=True)
    except Exception:  # noqa: BLE001 - any failure means unhealthy; details go to the log only
        raise HTTPException(503, UNAVAILABLE_DETAIL, headers={"Retry-After": str(RETRY_AFTER_S)}) from None
    from moladis.app import __version__

    return schemas.Health(
        status="ok",
        database="sqlite" if settings.is_sqlite else "postgresql",
        pipeline_version=_pipeline_version(),
        version=__version__,
    )

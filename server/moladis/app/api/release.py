"""The route class of every API router: the route's own thread-pool job ends with no pooled
connection checked out.

FastAPI runs a sync route and then, as a separate thread-pool job, validates and serializes its
return value. A request holding a connection between those jobs holds it while waiting for a
thread; with more requests in flight than pooled connections, the threads can all be taken by
requests waiting for a connection (deps.release_connection; tests/app/test_concurrency.py). So
the route's return value is validated against its response model here, in the route's job
(lazy loads included, exactly as FastAPI would), and the transaction is ended before the job
returns; FastAPI's own pass then meets finished models and no database. Doing it in the route
class, not in each route, keeps it true for routes added later; the endpoint's signature (plus
the cached session, which has no OpenAPI footprint) is what FastAPI sees, so the API and the
OpenAPI document do not change."""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable
from typing import Any

from fastapi import Response
from fastapi.routing import APIRoute
from sqlalchemy.orm import Session

from moladis.app.api.deps import SessionDep

_DB_PARAM = "_moladis_release_db"


class ReleasingRoute(APIRoute):
    def __init__(self, path: str, endpoint: Callable[..., Any], **kwargs: Any) -> None:
        if inspect.iscoroutinefunction(endpoint):
            raise TypeError(f"{endpoint.__name__}: API routes are sync (the session is sync)")
        # The signature with names resolved in the endpoint's module, plus the request's session
        # (get_db is cached per request: the same Session the dependencies and the route use).
        signature = inspect.signature(endpoint, eval_str=True)
        params = [*signature.parameters.values(),
                  inspect.Parameter(_DB_PARAM, inspect.Parameter.KEYWORD_ONLY, annotation=SessionDep)]

        @functools.wraps(endpoint)
        def releasing(**values: Any) -> Any:
            db: Session = values.pop(_DB_PARAM)
            result = endpoint(**values)
            field = self.response_field
            if field is not None and not isinstance(result, Response):
                value, errors = field.validate(result, {}, loc=("response",))
                if not errors:  # else FastAPI's own pass raises its ResponseValidationError
                    result = value
            # Rollback, as close() at teardown would: ends a read transaction; anything the route
            # did not commit is discarded, as before. Expired rows no longer matter: validated.
            db.rollback()
            return result

        releasing.__signature__ = signature.replace(parameters=params)  # type: ignore[attr-defined]
        super().__init__(path, releasing, **kwargs)

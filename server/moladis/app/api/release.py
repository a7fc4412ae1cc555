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
OpenAPI document do not change.

The route's job also does what used to be jobs of their own (issue 25 round 6): the
authentication and access checks the `Deferred` dependencies left for it (api/deps.py), and the
JSON of a response model, which FastAPI would validate a second time and serialize in another
job. A read is one thread-pool job, not two or three."""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable
from typing import Any

from fastapi import Request, Response
from fastapi.datastructures import DefaultPlaceholder
from fastapi.dependencies.models import Dependant
from fastapi.exceptions import RequestValidationError
from fastapi.routing import APIRoute
from sqlalchemy.orm import Session
from starlette.concurrency import run_in_threadpool

from moladis.app.api.deps import Deferred, SessionDep, run_deferred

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
            # The dependencies' deferred work, in the order FastAPI solved them (the values'
            # order: no dependency takes a Deferred one's value)
            values = {k: v.result() if isinstance(v, Deferred) else v for k, v in values.items()}
            result = endpoint(**values)
            field = self.response_field
            if field is not None and not isinstance(result, Response):
                value, errors = field.validate(result, {}, loc=("response",))
                if not errors:  # else FastAPI's own pass raises its ResponseValidationError
                    result = value
                    if self._json_here:
                        result = Response(field.serialize_json(value, by_alias=self.response_model_by_alias),
                                          status_code=self.status_code or 200, media_type="application/json")
            # Rollback, as close() at teardown would: ends a read transaction; anything the route
            # did not commit is discarded, as before. Expired rows no longer matter: validated.
            db.rollback()
            return result

        releasing.__signature__ = signature.replace(parameters=params)  # type: ignore[attr-defined]
        super().__init__(path, releasing, **kwargs)
        # The JSON written here, as FastAPI's fast path would write it (pydantic's serialize_json,
        # no second validation), unless the route asks for something that path does differently
        self._json_here = (isinstance(self.response_class, DefaultPlaceholder) and self.response_field is not None
                           and self.response_model_include is None and self.response_model_exclude is None
                           and not (self.response_model_exclude_unset or self.response_model_exclude_defaults
                                    or self.response_model_exclude_none)
                           and not _sets_response(self.dependant))

    def get_route_handler(self) -> Callable[[Request], Any]:
        handler = super().get_route_handler()

        async def app(request: Request) -> Response:
            try:
                return await handler(request)
            except RequestValidationError:
                # A bad parameter was found after the dependencies were solved but before the
                # route's job ran their deferred checks: run them first, so a bad token or a row
                # the user may not see answers as before (401, 403, 404), not 422.
                await run_in_threadpool(run_deferred, request)
                raise

        return app


def _sets_response(dependant: Dependant) -> bool:
    """Whether the route or a dependency takes FastAPI's `Response` (headers, cookies, status),
    which FastAPI merges only into a response it builds itself."""
    return dependant.response_param_name is not None or any(_sets_response(d) for d in dependant.dependencies)

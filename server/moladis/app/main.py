"""The FastAPI application, built by `create_app` (engines are made here, not at import)."""

from __future__ import annotations

import gc
import logging
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.middleware.cors import CORSMiddleware
from isal import isal_zlib
from starlette.datastructures import Headers
from starlette.middleware.gzip import DEFAULT_EXCLUDED_CONTENT_TYPES, GZipResponder, IdentityResponder
from fastapi.responses import JSONResponse
from fastapi.routing import APIRoute
from sqlalchemy.exc import DataError
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.types import ASGIApp, Receive, Scope, Send

from moladis.app import __version__
from moladis.app.api.main import API_PREFIX, ERRORS, api_router
from moladis.app.core.config import Settings, get_settings
from moladis.app.core.db import RETRY_AFTER_S, UNAVAILABLE_DETAIL, make_engine, make_probe_engine, make_sessionmaker, settings_timeouts, unavailable_errors
from moladis.app.core.headers import SecurityHeaders
from moladis.app.core.limits import BodySizeLimit, BodyTooLarge
from moladis.app.crud.errors import CaptureLogError, CrudError
from moladis.app.crud.media import VideoRejected
from moladis.app.api.routes.media import VIDEO_UPLOAD_PATH
from moladis.app.media.store import MediaStoreError, make_media_store
from moladis.app.web import mount_web
from moladis.kinematics import fit_kernels

log = logging.getLogger("moladis.app")


def operation_id(route: APIRoute) -> str:
    """Stable, readable ids for the generated TypeScript client: `<tag>-<function name>`."""
    return f"{route.tags[0]}-{route.name}" if route.tags else route.name


def _validation_message(exc: RequestValidationError) -> str:
    first = exc.errors()[0] if exc.errors() else {}
    loc = ".".join(str(p) for p in first.get("loc", ()) if p not in ("body", "query", "path"))
    msg = first.get("msg", "invalid value")
    return f"Invalid request: {loc}: {msg}" if loc else f"Invalid request: {msg}"


def install_error_handlers(app: FastAPI) -> None:
    @app.exception_handler(CaptureLogError)
    async def _capture(_: Request, exc: CaptureLogError) -> JSONResponse:
        return JSONResponse({"detail": exc.detail, "code": exc.code, "offset": exc.offset}, status_code=exc.status_code)

    @app.exception_handler(VideoRejected)  # issue 21: a refused clip says why, with a code
    async def _video(_: Request, exc: VideoRejected) -> JSONResponse:
        return JSONResponse({"detail": exc.detail, "code": exc.code}, status_code=exc.status_code)

    @app.exception_handler(MediaStoreError)
    async def _media_store(request: Request, exc: MediaStoreError) -> JSONResponse:
        log.warning("media store failed on %s %s: %s", request.method, request.url.path, exc)
        return JSONResponse({"detail": "The media store is unavailable; try again later"}, status_code=503,
                            headers={"Retry-After": str(RETRY_AFTER_S)})

    @app.exception_handler(CrudError)
    async def _crud(_: Request, exc: CrudError) -> JSONResponse:
        return JSONResponse({"detail": exc.detail}, status_code=exc.status_code)

    @app.exception_handler(RequestValidationError)
    async def _invalid(_: Request, exc: RequestValidationError) -> JSONResponse:
        errors = [{"loc": list(e.get("loc", ())), "msg": e.get("msg", ""), "type": e.get("type", "")} for e in exc.errors()]
        return JSONResponse({"detail": _validation_message(exc), "errors": errors}, status_code=422)

    @app.exception_handler(StarletteHTTPException)
    async def _http(_: Request, exc: StarletteHTTPException) -> JSONResponse:
        body = {"detail": exc.detail, **({"code": exc.code} if isinstance(exc, BodyTooLarge) else {})}
        return JSONResponse(body, status_code=exc.status_code, headers=exc.headers)

    async def _unavailable(request: Request, exc: Exception) -> JSONResponse:
        log.warning("database unavailable on %s %s: %s", request.method, request.url.path, exc)
        return JSONResponse({"detail": UNAVAILABLE_DETAIL}, status_code=503,
                            headers={"Retry-After": str(RETRY_AFTER_S)})

    for error in unavailable_errors():
        app.add_exception_handler(error, _unavailable)

    @app.exception_handler(DataError)
    async def _unstorable(request: Request, exc: DataError) -> JSONResponse:
        # A value that passed validation but the database refuses (PostgreSQL text holds no NUL
        # character; a number out of a column's range): the client's input, so a 422. The
        # session rolls back on close, so nothing is half-written.
        log.info("value refused by the database on %s %s: %s", request.method, request.url.path, exc.orig)
        return JSONResponse({"detail": "Invalid request: a value the database cannot store "
                                       "(for example a NUL character in a text)"}, status_code=422)
    # Any other exception: core/headers.py answers a short JSON 500 (the trace goes to the log).


@asynccontextmanager
async def lifespan(app: FastAPI) -> AsyncIterator[None]:
    # Everything imported and built so far lives as long as the process: move it out of the
    # cyclic collector's reach. Without this, a full collection during a 10,000-row squad query
    # walks every module object too and turns a 15 ms request into 60 ms (bench/server.md).
    if not gc.get_freeze_count():  # once per process (tests start many apps)
        # The constrained fit's compiled kernels: loaded from numba's cache (or compiled, the
        # first time on a machine) here, not in the first upload.
        fit_kernels.warm_up()
        gc.collect()
        gc.freeze()
    yield
    app.state.engine.dispose()
    app.state.probe_engine.dispose()


# Compression where it pays: a throw's detail (~0.5 MB) or a long trend shrink 5-10x, which a
# field connection feels; a squad board of 6 kB does not. At zlib level 6 gzip was 28 % of a
# 1,000-throw trend request on 8b03058 (bench_profile.py; bench/server.md); zlib level 1 still
# cost 1.5 ms CPU of a 103 kB trend. ISA-L (isal) level 1 writes the same gzip format in 0.35 ms,
# and smaller (25.0 kB against 27.2 kB; bench_split.py, issue 25 round 4, load ~14).
GZIP_MIN_BYTES = 16 * 1024
GZIP_LEVEL = 1  # ISA-L's levels are 0-3
_EXCLUDED_TYPES = tuple(t.partition(";")[0].strip().lower() for t in DEFAULT_EXCLUDED_CONTENT_TYPES)


class IsalGZipResponder(GZipResponder):
    """Starlette's gzip responder (streaming, Vary, excluded types, large bodies in a thread)
    with ISA-L's compressor in place of zlib's."""

    @property
    def compressor(self):  # noqa: ANN201 - isal_zlib's Compress, zlib's API
        if self._compressor is None:
            self._compressor = isal_zlib.compressobj(self.compresslevel, isal_zlib.DEFLATED, 16 + isal_zlib.MAX_WBITS)
        return self._compressor


class ApiGzip:
    """Starlette's GZipMiddleware for /api answers only (pure ASGI, so streaming and errors pass
    as they are), compressing with ISA-L."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http" or not scope["path"].startswith("/api/"):
            await self.app(scope, receive, send)
            return
        responder: ASGIApp
        if "gzip" in Headers(scope=scope).get("Accept-Encoding", ""):
            responder = IsalGZipResponder(self.app, GZIP_MIN_BYTES, compresslevel=GZIP_LEVEL,
                                          exclude_content_types=_EXCLUDED_TYPES)
        else:
            responder = IdentityResponder(self.app, GZIP_MIN_BYTES, exclude_content_types=_EXCLUDED_TYPES)
        await responder(scope, receive, send)


def create_app(settings: Settings | None = None, *, serve_web: bool = True) -> FastAPI:
    settings = settings or get_settings()
    app = FastAPI(
        lifespan=lifespan,
        title="MOLADIS",
        version=__version__,
        description="Discus throw captures, kinematics, trends and squad comparison.",
        openapi_url="/api/openapi.json",
        docs_url="/api/docs",
        redoc_url=None,
        generate_unique_id_function=operation_id,
    )
    app.state.settings = settings
    app.state.engine = make_engine(settings.database_url, timeouts=settings_timeouts(settings))
    app.state.sessionmaker = make_sessionmaker(app.state.engine)
    app.state.probe_engine = make_probe_engine(settings.database_url, timeouts=settings_timeouts(settings))
    app.state.media_store = make_media_store(settings.media, settings.data_dir)  # issue 21
    install_error_handlers(app)
    app.include_router(api_router, prefix=API_PREFIX, responses=ERRORS)
    if settings.cors_origins:  # closed unless configured
        app.add_middleware(
            CORSMiddleware,
            allow_origins=list(settings.cors_origins),
            allow_methods=["GET", "POST", "PATCH", "DELETE"],
            allow_headers=["Authorization", "Content-Type"],
        )
    app.add_middleware(BodySizeLimit, max_body_bytes=settings.max_upload_bytes,
                       larger=((VIDEO_UPLOAD_PATH, settings.media.max_video_bytes),))
    # A throw's detail carries ~2,900 samples of trajectory as JSON (~0.5 MB); gzip makes it a
    # fraction of that on a field connection. Precompressed static files already carry their
    # Content-Encoding and pass through untouched.
    # Only /api: web.py sends the build's own brotli/gzip copies with their Vary header.
    app.add_middleware(ApiGzip)
    app.add_middleware(SecurityHeaders)  # added last: the outermost, so every answer has them
    if serve_web:
        mount_web(app, settings.web_dist)
    return app

"""A throw's video clip (issue 21): upload once, read with HTTP range requests (a <video>
element seeks with them), under the throw's own access rules (VisibleThrow: another coach's or
athlete's throw is a 404, its clip too)."""

from __future__ import annotations

import math
from typing import Annotated

from fastapi.responses import JSONResponse
from fastapi import APIRouter, Depends, Query, Request, Response

from moladis.app import schemas
from moladis.app.api.deps import CurrentUser, SessionDep, VisibleThrow
from moladis.app.api.release import ReleasingRoute
from moladis.app.crud import media as crud
from moladis.app.media.ranges import Unsatisfiable, parse_range
from moladis.app.media.store import MediaStore

router = APIRouter(route_class=ReleasingRoute, prefix="/throws", tags=["media"])

# The body-size middleware lets requests on this path through up to the video limit.
VIDEO_UPLOAD_PATH = r"^/api/throws/[^/]+/video$"


def get_media_store(request: Request) -> MediaStore:
    return request.app.state.media_store


MediaStoreDep = Annotated[MediaStore, Depends(get_media_store)]


async def video_body(request: Request) -> tuple[bytes, str]:
    """The clip's bytes and type, refused before reading when the header already says too much
    or the wrong type."""
    content_type = crud.media_type(request.headers.get("content-type"))
    limit = request.app.state.settings.media.max_video_bytes
    declared = request.headers.get("content-length")
    if declared is not None and declared.isdigit() and int(declared) > limit:
        raise crud.VideoRejected(413, "video_too_large", f"Video too large: the limit is {limit} bytes, got {declared}")
    chunks: list[bytes] = []
    seen = 0
    async for chunk in request.stream():
        seen += len(chunk)
        if seen > limit:
            raise crud.VideoRejected(413, "video_too_large",
                                     f"Video too large: the limit is {limit} bytes, got more than that")
        chunks.append(chunk)
    return b"".join(chunks), content_type


VideoBody = Annotated[tuple[bytes, str], Depends(video_body)]
Finite = Annotated[float, Query(ge=-3600, le=3600)]

UPLOAD_RESPONSES = {
    200: {"model": schemas.VideoPublic, "description": "Already stored (same bytes): the stored clip"},
    403: {"model": schemas.ErrorPublic, "description": "Not the throw's uploader or its athlete's coach"},
    409: {"model": schemas.ErrorPublic, "description": "The throw already has a different clip"},
    413: {"model": schemas.ErrorPublic, "description": "Larger than MOLADIS_MAX_VIDEO_BYTES (code video_too_large)"},
    415: {"model": schemas.ErrorPublic,
          "description": "Not video/webm or video/mp4, or the bytes are not what the type says "
                         "(code unsupported_video_type or video_content_mismatch)"},
}


@router.put("/{throw_id}/video", status_code=201, responses=UPLOAD_RESPONSES,
            openapi_extra={"requestBody": {"required": True, "content": {
                t: {"schema": {"type": "string", "format": "binary"}} for t in crud.VIDEO_TYPES}}})
def upload_video(
    throw: VisibleThrow,
    body: VideoBody,
    response: Response,
    user: CurrentUser,
    db: SessionDep,
    store: MediaStoreDep,
    offset_s: Finite,
    duration_s: Annotated[float, Query(ge=0, le=600)] = 0.0,
    width: Annotated[int, Query(ge=0, le=16384)] = 0,
    height: Annotated[int, Query(ge=0, le=16384)] = 0,
    frame_rate_hz: Annotated[float, Query(ge=0, le=1000)] = 0.0,
    sync_method: Annotated[str, Query(pattern="^(set_time|status_arrival)$")] = "set_time",
) -> schemas.VideoPublic:
    """Store the throw's clip (the raw bytes as the body). `offset_s` places it on the capture's
    time axis: capture time = clip time + offset_s. The same bytes again answer 200 and store
    nothing."""
    data, content_type = body
    if not all(math.isfinite(v) for v in (offset_s, duration_s, frame_rate_hz)):
        raise crud.VideoRejected(422, "invalid_clip_meta", "offset_s, duration_s and frame_rate_hz must be finite")
    meta = crud.ClipMeta(offset_s=offset_s, duration_s=duration_s, width=width, height=height,
                         frame_rate_hz=frame_rate_hz, sync_method=sync_method)
    row, created = crud.store_video(db, store, user=user, throw=throw, data=data, content_type=content_type, meta=meta)
    response.status_code = 201 if created else 200
    return schemas.VideoPublic.model_validate(row)


@router.get("/{throw_id}/videos")
def list_videos(throw: VisibleThrow, db: SessionDep) -> list[schemas.VideoPublic]:
    """The throw's clips: none (made without a camera, or before videos existed) or one. A
    list, so a throw without video is an ordinary 200, not an error the browser reports."""
    row = db.get(crud.ThrowMedia, throw.id)
    return [] if row is None else [schemas.VideoPublic.model_validate(row)]


@router.get("/{throw_id}/video", response_class=Response, responses={
    200: {"content": {t: {} for t in crud.VIDEO_TYPES}, "description": "The whole clip"},
    206: {"content": {t: {} for t in crud.VIDEO_TYPES}, "description": "The byte range asked for"},
    416: {"model": schemas.ErrorPublic, "description": "The range starts past the end"},
})
def read_video(throw: VisibleThrow, request: Request, db: SessionDep, store: MediaStoreDep) -> Response:
    """The clip's bytes; a `Range: bytes=a-b` header gets a 206 with that part (seeking)."""
    return _video_response(throw, request, db, store)


@router.head("/{throw_id}/video", response_class=Response, include_in_schema=False)
def head_video(throw: VisibleThrow, request: Request, db: SessionDep, store: MediaStoreDep) -> Response:
    """GET's headers without the body (a player asking the size first)."""
    return _video_response(throw, request, db, store)


def _video_response(throw, request: Request, db, store: MediaStore) -> Response:  # noqa: ANN001
    row = crud.get_video(db, throw=throw)
    size = row.size_bytes
    headers = {"Accept-Ranges": "bytes", "ETag": f'"{row.sha256}"', "Cache-Control": "private, max-age=3600"}
    header = request.headers.get("range")
    if_range = request.headers.get("if-range")
    if if_range is not None and if_range.strip() != headers["ETag"]:
        header = None  # the client holds another version: send it all (RFC 9110 §13.1.5)
    try:
        wanted = parse_range(header, size)
    except Unsatisfiable:
        # The one error body every route writes (a player reads only the status and Content-Range).
        detail = f"range not satisfiable: the clip has {size} bytes, got Range: {header}"
        return JSONResponse({"detail": detail, "code": "range_not_satisfiable"}, status_code=416,
                            headers={**headers, "Content-Range": f"bytes */{size}"})
    head = request.method == "HEAD"
    if wanted is None:
        body = b"" if head else store.read(row.storage_key)
        return Response(body, status_code=200, media_type=row.content_type,
                        headers={**headers, "Content-Length": str(size)})
    body = b"" if head else store.read(row.storage_key, wanted.start, wanted.end)
    return Response(body, status_code=206, media_type=row.content_type, headers={
        **headers, "Content-Range": f"bytes {wanted.start}-{wanted.end}/{size}", "Content-Length": str(wanted.length)})

"""A throw's video clip: stored once (idempotent by content), read by range, deleted with the
throw. The bytes go to the media store first and the row second, so a row never names bytes
that are not there; a failed or lost race leaves at worst an object no row names, which the
loser deletes."""

from __future__ import annotations

import hashlib
import uuid
from dataclasses import dataclass

from sqlalchemy import select
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from moladis.app.crud import access
from moladis.app.crud.errors import ConflictError, CrudError, ForbiddenError, NotFoundError
from moladis.app.media.store import MediaStore
from moladis.app.models import Athlete, Throw, ThrowMedia, User

# What browsers record: WebM (VP8/VP9, Chrome's MediaRecorder and our WebCodecs muxer) and MP4
# (Safari, and H.264 phones). The first bytes must say the same as the Content-Type.
VIDEO_TYPES = {"video/webm": "webm", "video/mp4": "mp4"}
SYNC_METHODS = ("set_time", "status_arrival")
VIDEO_NOT_FOUND = "Video not found"
VIDEO_EXISTS = "This throw already has a different video"


class VideoRejected(CrudError):
    """A clip the server will not store, with a machine-readable `code` beside the message."""

    def __init__(self, status_code: int, code: str, detail: str) -> None:
        super().__init__(detail)
        self.status_code = status_code
        self.code = code


def media_type(content_type: str | None) -> str:
    base = (content_type or "").split(";", 1)[0].strip().lower()
    if base not in VIDEO_TYPES:
        raise VideoRejected(415, "unsupported_video_type",
                            f"Unsupported video type: expected one of {', '.join(VIDEO_TYPES)}, got {base or 'none'!r}")
    return base


def sniff_type(data: bytes) -> str | None:
    if data[:4] == b"\x1a\x45\xdf\xa3":  # EBML header: Matroska / WebM
        return "video/webm"
    if data[4:8] == b"ftyp":
        return "video/mp4"
    return None


def check_content(data: bytes, declared: str) -> None:
    if not data:
        raise VideoRejected(422, "empty_video", "Empty video: expected the clip's bytes, got 0 bytes")
    found = sniff_type(data)
    if found != declared:
        head = data[:8].hex()
        raise VideoRejected(415, "video_content_mismatch",
                            f"The bytes are not {declared}: its first bytes are {head}"
                            + (f" ({found})" if found else " (no known video container)"))


@dataclass(frozen=True)
class ClipMeta:
    offset_s: float
    duration_s: float
    width: int
    height: int
    frame_rate_hz: float
    sync_method: str


def get_video(db: Session, *, throw: Throw) -> ThrowMedia:
    row = db.get(ThrowMedia, throw.id)
    if row is None:
        raise NotFoundError(VIDEO_NOT_FOUND)
    return row


def require_uploader(db: Session, *, user: User, throw: Throw) -> None:
    """Whoever uploaded the throw, or whoever manages its athlete, may add its clip."""
    if throw.uploaded_by == user.id:
        return
    try:
        access.require_athlete_manager(db, user, db.get(Athlete, throw.athlete_id))
    except ForbiddenError:
        raise ForbiddenError("Only the throw's uploader or its athlete's coach may add its video") from None


def _same(row: ThrowMedia, sha: str) -> ThrowMedia:
    if row.sha256 != sha:
        raise ConflictError(VIDEO_EXISTS)
    return row


def store_video(
    db: Session, store: MediaStore, *, user: User, throw: Throw, data: bytes, content_type: str, meta: ClipMeta
) -> tuple[ThrowMedia, bool]:
    """Returns (row, created). The same bytes again return the stored row (an upload retried after
    a lost answer); different bytes for a throw that has a clip are a conflict: nothing stored is
    replaced."""
    require_uploader(db, user=user, throw=throw)
    check_content(data, content_type)
    sha = hashlib.sha256(data).hexdigest()
    existing = db.get(ThrowMedia, throw.id)
    if existing is not None:
        return _same(existing, sha), False
    key = f"throws/{throw.id}/{sha[:16]}.{VIDEO_TYPES[content_type]}"
    store.put(key, data, content_type=content_type)
    row = ThrowMedia(
        throw_id=throw.id, storage_key=key, content_type=content_type, size_bytes=len(data), sha256=sha,
        offset_s=meta.offset_s, duration_s=meta.duration_s, width=meta.width, height=meta.height,
        frame_rate_hz=meta.frame_rate_hz, sync_method=meta.sync_method, uploaded_by=user.id,
    )
    db.add(row)
    try:
        db.commit()
    except IntegrityError:  # a concurrent upload for this throw won, or the throw was deleted
        db.rollback()
        winner = db.get(ThrowMedia, throw.id)
        if winner is None or winner.storage_key != key:
            store.delete(key)
        if winner is None:
            raise NotFoundError("Throw not found") from None
        return _same(winner, sha), False
    return row, True


def video_key_for_delete(db: Session, *, throw_id: uuid.UUID) -> str | None:
    """Read before the throw goes (the row cascades away with it)."""
    return db.scalar(select(ThrowMedia.storage_key).where(ThrowMedia.throw_id == throw_id))


def delete_stored(store: MediaStore, key: str | None) -> None:
    """After the throw's delete committed: the bytes go last, so a failure here leaves an
    unreferenced object, never a row naming missing bytes."""
    if key is not None:
        store.delete(key)

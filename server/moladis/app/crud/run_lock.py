"""One run at a time of a long job, across every worker and process (issue 24, row 13:
"reprocess all" twice at once did the work twice and raced on the same rows)."""

from __future__ import annotations

import datetime as dt
from collections.abc import Iterator
from contextlib import contextmanager

from sqlalchemy import delete
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from moladis.app.crud.errors import ConflictError
from moladis.app.models import RunLock, utcnow

# A run whose process died leaves its row: past this it no longer holds anyone back.
STALE_AFTER = dt.timedelta(hours=1)


@contextmanager
def held(db: Session, *, name: str, what: str) -> Iterator[None]:
    """Holds `name` for the block, or raises ConflictError naming when the running one started."""
    now = utcnow()
    db.execute(delete(RunLock).where(RunLock.name == name, RunLock.started_at < now - STALE_AFTER))
    db.add(RunLock(name=name, started_at=now))
    try:
        db.commit()
    except IntegrityError:
        db.rollback()
        running = db.get(RunLock, name)
        since = running.started_at.isoformat(timespec="seconds") if running else "just now"
        raise ConflictError(f"A {what} run is already going (started {since}); try again when it is over") from None
    try:
        yield
    finally:
        db.rollback()  # whatever the block left open; its own work is committed by it
        db.execute(delete(RunLock).where(RunLock.name == name))
        db.commit()

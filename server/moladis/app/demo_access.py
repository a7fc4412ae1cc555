"""The published demo password only where nobody else can reach it (issue 24, row 4).

`make run-tls` seeds the demo (its password is in the README) and listens on every address, so
anyone on the field's Wi-Fi could log in as the demo coach. When `moladis serve` listens on
anything but loopback, every demo login still holding the published password gets this
install's own random one instead (kept in `<data dir>/demo_password`, 0600), printed at start
for the coach at the field. On loopback nothing changes.
"""

from __future__ import annotations

import ipaddress
import os
import secrets
from pathlib import Path

from sqlalchemy import select
from sqlalchemy.orm import Session

from moladis.app.core.security import hash_password, verify_password
from moladis.app.demo import DEMO_PASSWORD
from moladis.app.models import User

PASSWORD_FILE = "demo_password"


def is_loopback(host: str) -> bool:
    """Only loopback addresses and `localhost`; `0.0.0.0`, `::`, a LAN address or any other
    name may be reached from the network."""
    if host.strip().lower() == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def install_demo_password(data_dir: Path) -> str:
    path = data_dir / PASSWORD_FILE
    if path.exists():
        return path.read_text().strip()
    data_dir.mkdir(parents=True, exist_ok=True)
    password = secrets.token_urlsafe(12)
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(fd, "w") as fh:
        fh.write(password)
    return password


def secure_demo_logins(db: Session, *, data_dir: Path, host: str) -> str | None:
    """The password the demo logins take on this install when `host` is not loopback (None on
    loopback, or when there are no demo logins). Commits."""
    if is_loopback(host):
        return None
    demo_users = list(db.scalars(select(User).where(User.is_demo.is_(True))))
    if not demo_users:
        return None
    password = install_demo_password(data_dir)
    new_hash = None
    for user in demo_users:
        if verify_password(DEMO_PASSWORD, user.hashed_password):
            new_hash = new_hash or hash_password(password)
            user.hashed_password = new_hash
    db.commit()
    return password

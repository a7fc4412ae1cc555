"""Settings, read from the environment by one function (never at import time).

Every environment name the server reads is listed in ENV_NAMES so the docker-compose test can
check that the compose file sets only names that exist.
"""

from __future__ import annotations

import ipaddress
import os
import secrets
from dataclasses import dataclass, field
from pathlib import Path

from moladis.app.media.config import MediaSettings, media_settings

ENV_NAMES: tuple[str, ...] = (
    "MOLADIS_DATABASE_URL",
    "MOLADIS_SECRET_KEY",
    "MOLADIS_DATA_DIR",
    "MOLADIS_TOKEN_EXPIRE_MINUTES",
    "MOLADIS_CORS_ORIGINS",
    "MOLADIS_MAX_UPLOAD_BYTES",
    "MOLADIS_LOGIN_MAX_ATTEMPTS",
    "MOLADIS_LOGIN_WINDOW_S",
    "MOLADIS_WEB_DIST",
    "MOLADIS_WORKERS",
    "MOLADIS_TRUSTED_PROXIES",
    "MOLADIS_REQUEST_TIMEOUT_S",
    "MOLADIS_DB_LOCK_TIMEOUT_S",
    "MOLADIS_DB_STATEMENT_TIMEOUT_S",
    "MOLADIS_DB_POOL_TIMEOUT_S",
)

# The repository root, for web/dist when the package runs from the checkout (editable install).
REPO_ROOT = Path(__file__).resolve().parents[4]


class SettingsError(RuntimeError):
    """A setting is missing or malformed; the message names the variable."""


@dataclass(frozen=True)
class Settings:
    database_url: str
    secret_key: str = field(repr=False)
    data_dir: Path = Path("data")
    token_expire_minutes: int = 14 * 60  # i23: a training day, 07:00 to 21:00 (8 h ended before the evening session)
    cors_origins: tuple[str, ...] = ()
    # A 6 s, 476 Hz capture is ~60 kB as base64; 4 MiB leaves room for long captures, not abuse.
    max_upload_bytes: int = 4 * 1024 * 1024
    login_max_attempts: int = 5
    login_window_s: int = 3600  # failures count for an hour (ASVS 2.2.1 counts per hour)
    web_dist: Path = REPO_ROOT / "web" / "dist"
    workers: int = 1
    # Addresses or networks of the reverse proxies whose X-Forwarded-For is believed; none by default.
    trusted_proxies: tuple[str, ...] = ()
    # How long a client waits for an answer: deploy/moladis-site.caddy's response_header_timeout.
    # Every database wait is shorter, so a stuck database answers 503 (retry) before the proxy
    # gives up, and its worker thread is free again (issue 24, row 3).
    request_timeout_s: int = 30
    db_lock_timeout_s: int = 10  # SQLite busy_timeout, PostgreSQL lock_timeout
    db_statement_timeout_s: int = 20  # PostgreSQL statement_timeout; SQLite: interrupted past it
    db_pool_timeout_s: int = 10  # waiting for a pooled connection
    # Where throw videos are kept and their limits (issue 21; media/config.py reads them).
    media: MediaSettings = field(default_factory=MediaSettings)

    @property
    def is_sqlite(self) -> bool:
        return self.database_url.startswith("sqlite")


def _int(env: dict[str, str], name: str, default: int, minimum: int = 1) -> int:
    raw = env.get(name)
    if raw is None or raw == "":
        return default
    try:
        value = int(raw)
    except ValueError:
        raise SettingsError(f"{name} must be an integer, got {raw!r}") from None
    if value < minimum:
        raise SettingsError(f"{name} must be >= {minimum}, got {value}")
    return value


def _networks(env: dict[str, str], name: str) -> tuple[str, ...]:
    """Comma-separated IP addresses or CIDR networks, each checked (a typo must not trust nobody
    silently, nor everybody)."""
    out = []
    for item in (i.strip() for i in env.get(name, "").split(",")):
        if not item:
            continue
        try:
            ipaddress.ip_network(item, strict=False)
        except ValueError:
            raise SettingsError(
                f"{name} must list IP addresses or networks (e.g. 172.30.58.2 or 10.0.0.0/8), got {item!r}"
            ) from None
        out.append(item)
    return tuple(out)


def normalize_database_url(url: str) -> str:
    """Plain `postgresql://` URLs mean psycopg 3 here (SQLAlchemy would pick psycopg2)."""
    for prefix in ("postgresql://", "postgres://"):
        if url.startswith(prefix):
            return "postgresql+psycopg://" + url[len(prefix):]
    return url


def _local_secret(data_dir: Path) -> str:
    """A per-install random key for the default SQLite setup, kept beside the database so every
    worker and restart signs tokens with the same key. PostgreSQL deployments must set one."""
    path = data_dir / "secret_key"
    if path.exists():
        return path.read_text().strip()
    data_dir.mkdir(parents=True, exist_ok=True)
    key = secrets.token_urlsafe(48)
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(fd, "w") as fh:
        fh.write(key)
    return key


def get_settings(environ: dict[str, str] | None = None) -> Settings:
    env = dict(os.environ if environ is None else environ)
    data_dir = Path(env.get("MOLADIS_DATA_DIR") or "data")
    url = env.get("MOLADIS_DATABASE_URL") or ""
    default_db = url == ""
    if default_db:
        url = f"sqlite:///{(data_dir / 'moladis.db').as_posix()}"
    url = normalize_database_url(url)
    secret = env.get("MOLADIS_SECRET_KEY") or ""
    if not secret:
        if not default_db:
            raise SettingsError(
                "MOLADIS_SECRET_KEY is required when MOLADIS_DATABASE_URL is set "
                "(only the default local SQLite setup generates its own key)"
            )
        secret = _local_secret(data_dir)
    if len(secret) < 32:  # HS256 wants a key of at least 256 bits (RFC 7518 3.2)
        raise SettingsError(f"MOLADIS_SECRET_KEY must be at least 32 characters, got {len(secret)}")
    origins = tuple(o.strip() for o in env.get("MOLADIS_CORS_ORIGINS", "").split(",") if o.strip())
    request_s = _int(env, "MOLADIS_REQUEST_TIMEOUT_S", 30)
    web_dist = Path(env["MOLADIS_WEB_DIST"]) if env.get("MOLADIS_WEB_DIST") else REPO_ROOT / "web" / "dist"
    return Settings(
        database_url=url,
        secret_key=secret,
        data_dir=data_dir,
        token_expire_minutes=_int(env, "MOLADIS_TOKEN_EXPIRE_MINUTES", 14 * 60),
        cors_origins=origins,
        max_upload_bytes=_int(env, "MOLADIS_MAX_UPLOAD_BYTES", 4 * 1024 * 1024),
        login_max_attempts=_int(env, "MOLADIS_LOGIN_MAX_ATTEMPTS", 5),
        login_window_s=_int(env, "MOLADIS_LOGIN_WINDOW_S", 3600),  # the documented hour (ASVS 2.2.1)
        web_dist=web_dist,
        workers=_int(env, "MOLADIS_WORKERS", 1),
        trusted_proxies=_networks(env, "MOLADIS_TRUSTED_PROXIES"),
        request_timeout_s=request_s,
        db_lock_timeout_s=_below(env, "MOLADIS_DB_LOCK_TIMEOUT_S", 10, request_s),
        db_statement_timeout_s=_below(env, "MOLADIS_DB_STATEMENT_TIMEOUT_S", 20, request_s),
        db_pool_timeout_s=_below(env, "MOLADIS_DB_POOL_TIMEOUT_S", 10, request_s),
        media=media_settings(env),
    )


def _below(env: dict[str, str], name: str, default: int, request_s: int) -> int:
    """A database wait, shorter than the request timeout (a shorter request timeout shortens
    the defaults with it)."""
    value = _int(env, name, min(default, max(1, request_s - 1)))
    if value >= request_s:
        raise SettingsError(f"{name} must be below MOLADIS_REQUEST_TIMEOUT_S ({request_s}), got {value}")
    return value

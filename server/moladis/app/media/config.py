"""Media settings, read from the environment by one function like core/config.py's.

They are kept apart from `Settings` so the store's configuration reads as one block; `Settings`
carries the result (`settings.media`)."""

from __future__ import annotations

import os
from dataclasses import dataclass, field

MEDIA_ENV_NAMES: tuple[str, ...] = (
    "MOLADIS_MEDIA_STORE",
    "MOLADIS_MAX_VIDEO_BYTES",
    "MOLADIS_S3_ENDPOINT_URL",
    "MOLADIS_S3_BUCKET",
    "MOLADIS_S3_PREFIX",
    "MOLADIS_S3_REGION",
    "MOLADIS_S3_ACCESS_KEY_ID",
    "MOLADIS_S3_SECRET_ACCESS_KEY",
)

STORE_KINDS = ("file", "s3")
# A clip is ~2 s before the motion to 1 s after it: 5-8 s of 720p at <= 4 Mbit/s is 2-4 MB.
# 32 MiB leaves room for 60 fps phones and long throws, not for a film.
DEFAULT_MAX_VIDEO_BYTES = 32 * 1024 * 1024


class MediaSettingsError(RuntimeError):
    """A media setting is missing or malformed; the message names the variable."""


@dataclass(frozen=True)
class S3Settings:
    bucket: str
    endpoint_url: str | None = None  # None: AWS itself; MinIO etc. give theirs
    prefix: str = ""
    region: str = "us-east-1"
    access_key_id: str | None = field(default=None, repr=False)
    secret_access_key: str | None = field(default=None, repr=False)


@dataclass(frozen=True)
class MediaSettings:
    store: str = "file"  # one of STORE_KINDS
    max_video_bytes: int = DEFAULT_MAX_VIDEO_BYTES
    s3: S3Settings | None = None


def media_settings(environ: dict[str, str] | None = None) -> MediaSettings:
    env = dict(os.environ if environ is None else environ)
    store = (env.get("MOLADIS_MEDIA_STORE") or "file").strip().lower()
    if store not in STORE_KINDS:
        raise MediaSettingsError(f"MOLADIS_MEDIA_STORE must be one of {', '.join(STORE_KINDS)}, got {store!r}")
    raw = env.get("MOLADIS_MAX_VIDEO_BYTES") or ""
    try:
        max_bytes = int(raw) if raw else DEFAULT_MAX_VIDEO_BYTES
    except ValueError:
        raise MediaSettingsError(f"MOLADIS_MAX_VIDEO_BYTES must be an integer, got {raw!r}") from None
    if max_bytes < 1024:
        raise MediaSettingsError(f"MOLADIS_MAX_VIDEO_BYTES must be >= 1024, got {max_bytes}")
    s3 = None
    if store == "s3":
        bucket = env.get("MOLADIS_S3_BUCKET") or ""
        if not bucket:
            raise MediaSettingsError("MOLADIS_S3_BUCKET is required when MOLADIS_MEDIA_STORE=s3")
        s3 = S3Settings(
            bucket=bucket,
            endpoint_url=env.get("MOLADIS_S3_ENDPOINT_URL") or None,
            prefix=env.get("MOLADIS_S3_PREFIX") or "",
            region=env.get("MOLADIS_S3_REGION") or "us-east-1",
            access_key_id=env.get("MOLADIS_S3_ACCESS_KEY_ID") or None,
            secret_access_key=env.get("MOLADIS_S3_SECRET_ACCESS_KEY") or None,
        )
    return MediaSettings(store=store, max_video_bytes=max_bytes, s3=s3)

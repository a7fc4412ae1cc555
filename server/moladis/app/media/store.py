"""Where clip bytes live. One small interface, two stores that pass the same tests
(tests/app/test_media_store.py): files under the data directory (the default) and an
S3-compatible object store (AWS S3, MinIO...) through boto3.

Keys are relative paths such as `throws/<uuid>/<sha256 prefix>.webm`: content-addressed, so two
different uploads racing for one throw never overwrite each other's bytes."""

from __future__ import annotations

import os
import re
import tempfile
from pathlib import Path
from typing import Protocol

from .config import MediaSettings

_KEY = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]*(/[A-Za-z0-9][A-Za-z0-9._-]*)*$")


class MediaStoreError(RuntimeError):
    """The store could not do what was asked (disk, network, permissions); the message says what."""


class MissingObject(MediaStoreError):
    """The key names nothing in the store."""


def check_key(key: str) -> str:
    if not _KEY.match(key) or ".." in key.split("/"):
        raise ValueError(f"media key must be a relative path of [A-Za-z0-9._-] parts, got {key!r}")
    return key


class MediaStore(Protocol):
    kind: str

    def put(self, key: str, data: bytes, *, content_type: str) -> None:
        """Store the bytes whole or not at all (a reader never sees a half-written object)."""

    def read(self, key: str, start: int = 0, end: int | None = None) -> bytes:
        """Bytes start..end inclusive (end None: to the last byte). MissingObject if absent."""

    def size(self, key: str) -> int | None:
        """The object's length in bytes, None if absent."""

    def delete(self, key: str) -> None:
        """Remove the object; absent is not an error (deletes are retried)."""


class FileMediaStore:
    kind = "file"

    def __init__(self, root: Path) -> None:
        self.root = Path(root)

    def _path(self, key: str) -> Path:
        return self.root / check_key(key)

    def put(self, key: str, data: bytes, *, content_type: str) -> None:
        path = self._path(key)
        path.parent.mkdir(parents=True, exist_ok=True)
        # Written beside the target and renamed over it: rename is atomic on one file system.
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".upload-")
        try:
            with os.fdopen(fd, "wb") as fh:
                fh.write(data)
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise

    def read(self, key: str, start: int = 0, end: int | None = None) -> bytes:
        path = self._path(key)
        try:
            with path.open("rb") as fh:
                fh.seek(start)
                return fh.read() if end is None else fh.read(max(0, end - start + 1))
        except FileNotFoundError:
            raise MissingObject(f"no media object {key!r}") from None

    def size(self, key: str) -> int | None:
        try:
            return self._path(key).stat().st_size
        except FileNotFoundError:
            return None

    def delete(self, key: str) -> None:
        path = self._path(key)
        path.unlink(missing_ok=True)
        # Leave no empty per-throw folder behind (the root itself stays).
        parent = path.parent
        while parent != self.root and parent.is_dir() and not any(parent.iterdir()):
            parent.rmdir()
            parent = parent.parent


class S3MediaStore:
    kind = "s3"

    def __init__(self, client, bucket: str, prefix: str = "") -> None:  # noqa: ANN001 (a boto3 S3 client)
        self.client = client
        self.bucket = bucket
        self.prefix = prefix.strip("/") + "/" if prefix.strip("/") else ""

    def _key(self, key: str) -> str:
        return self.prefix + check_key(key)

    def _error(self, exc: Exception, key: str) -> Exception:
        code = getattr(exc, "response", {}).get("Error", {}).get("Code", "")
        if code in ("NoSuchKey", "404", "NotFound"):
            return MissingObject(f"no media object {key!r}")
        return MediaStoreError(f"object store {self.bucket!r} failed on {key!r}: {exc}")

    def put(self, key: str, data: bytes, *, content_type: str) -> None:
        try:  # one PUT: S3 makes an object visible only once it is complete
            self.client.put_object(Bucket=self.bucket, Key=self._key(key), Body=data, ContentType=content_type)
        except Exception as exc:  # botocore's ClientError / EndpointConnectionError
            raise self._error(exc, key) from exc

    def read(self, key: str, start: int = 0, end: int | None = None) -> bytes:
        rng = f"bytes={start}-" if end is None else f"bytes={start}-{end}"
        try:
            answer = self.client.get_object(Bucket=self.bucket, Key=self._key(key), Range=rng)
            return answer["Body"].read()
        except Exception as exc:
            raise self._error(exc, key) from exc

    def size(self, key: str) -> int | None:
        try:
            return int(self.client.head_object(Bucket=self.bucket, Key=self._key(key))["ContentLength"])
        except Exception as exc:
            error = self._error(exc, key)
            if isinstance(error, MissingObject):
                return None
            raise error from exc

    def delete(self, key: str) -> None:
        try:
            self.client.delete_object(Bucket=self.bucket, Key=self._key(key))
        except Exception as exc:
            raise self._error(exc, key) from exc


def make_media_store(media: MediaSettings, data_dir: Path) -> MediaStore:
    if media.store == "file":
        return FileMediaStore(Path(data_dir) / "media")
    import boto3  # only deployments with an object store need it loaded
    from botocore.config import Config

    s3 = media.s3
    assert s3 is not None  # media_settings() refuses s3 without a bucket
    client = boto3.client(
        "s3", endpoint_url=s3.endpoint_url, region_name=s3.region,
        aws_access_key_id=s3.access_key_id, aws_secret_access_key=s3.secret_access_key,
        # Path-style addressing: MinIO and most self-hosted stores have no per-bucket DNS names.
        config=Config(s3={"addressing_style": "path"}, connect_timeout=5, read_timeout=30,
                      retries={"max_attempts": 3, "mode": "standard"}),
    )
    return S3MediaStore(client, s3.bucket, s3.prefix)

"""The two media stores behind one fixture: the file store, and the S3 store against an
S3-protocol server started here on 127.0.0.1.

No S3 server can be installed on this machine (no MinIO or Ceph package in the registries we
reach), so the S3 side runs against moto's server mode (`moto[server]`, a registry package):
a stand-in that speaks the S3 REST protocol over HTTP, so boto3 sends exactly the requests it
sends to AWS or MinIO (signing, Range headers, error codes). docker-compose.yml runs a real
MinIO for deployments."""

from __future__ import annotations

import socket
import uuid
from collections.abc import Iterator

import pytest

from moladis.app.media.store import FileMediaStore, MediaStore, S3MediaStore

BUCKET = "moladis-test-media"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="session")
def s3_server() -> Iterator[str]:
    from moto.server import ThreadedMotoServer

    port = _free_port()
    server = ThreadedMotoServer(ip_address="127.0.0.1", port=port, verbose=False)
    server.start()
    yield f"http://127.0.0.1:{port}"
    server.stop()


def s3_client(endpoint: str):  # noqa: ANN201
    import boto3
    from botocore.config import Config

    return boto3.client("s3", endpoint_url=endpoint, region_name="us-east-1", aws_access_key_id="test",
                        aws_secret_access_key="test-secret", config=Config(s3={"addressing_style": "path"}))


@pytest.fixture(params=["file", "s3"])
def media_store(request: pytest.FixtureRequest, tmp_path) -> Iterator[MediaStore]:  # noqa: ANN001
    if request.param == "file":
        yield FileMediaStore(tmp_path / "media")
        return
    client = s3_client(request.getfixturevalue("s3_server"))
    bucket = f"{BUCKET}-{uuid.uuid4().hex[:12]}"
    client.create_bucket(Bucket=bucket)
    yield S3MediaStore(client, bucket, prefix="moladis")
    for item in client.list_objects_v2(Bucket=bucket).get("Contents", []):
        client.delete_object(Bucket=bucket, Key=item["Key"])
    client.delete_bucket(Bucket=bucket)

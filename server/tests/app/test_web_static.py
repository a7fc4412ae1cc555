"""The web build as the server sends it: the precompressed copy the browser accepts, with its
Content-Encoding and Vary, and cache headers (a year for hashed assets, revalidate the rest)."""

from __future__ import annotations

import dataclasses
import gzip

import pytest
from fastapi.testclient import TestClient

from moladis.app.main import create_app
from moladis.app.web import accepted_encodings

CHUNK = b"export const speed_mps = 21;\n" * 200
FAKE_BROTLI = b"\x1b-not-really-brotli-but-the-server-never-decodes-it"


@pytest.fixture
def dist_client(backend, tmp_path):  # noqa: ANN201
    dist = tmp_path / "dist"
    (dist / "assets").mkdir(parents=True)
    (dist / "index.html").write_text("<!doctype html><title>MOLADIS app</title>")
    (dist / "index.html.gz").write_bytes(gzip.compress((dist / "index.html").read_bytes()))
    (dist / "sw.js").write_text("self.addEventListener('fetch', () => {});")
    (dist / "assets" / "chunk-abc123.js").write_bytes(CHUNK)
    (dist / "assets" / "chunk-abc123.js.gz").write_bytes(gzip.compress(CHUNK))
    (dist / "assets" / "chunk-abc123.js.br").write_bytes(FAKE_BROTLI)
    (dist / "icon.png").write_bytes(b"\x89PNG fake")
    app = create_app(dataclasses.replace(backend.settings, web_dist=dist))
    with TestClient(app) as c:
        yield c
    app.state.engine.dispose()


def raw_get(client: TestClient, path: str, accept_encoding: str) -> tuple[int, dict[str, str], bytes]:
    """The bytes on the wire, not decoded by the HTTP client."""
    with client.stream("GET", path, headers={"Accept-Encoding": accept_encoding}) as res:
        return res.status_code, dict(res.headers), b"".join(res.iter_raw())


def test_brotli_preferred_when_accepted(dist_client):
    status, headers, body = raw_get(dist_client, "/assets/chunk-abc123.js", "gzip, deflate, br, zstd")
    assert status == 200
    assert headers["content-encoding"] == "br" and body == FAKE_BROTLI
    assert headers["content-length"] == str(len(FAKE_BROTLI))
    assert headers["content-type"].startswith("text/javascript") or headers["content-type"].startswith("application/javascript")
    assert headers["vary"] == "Accept-Encoding"
    assert headers["cache-control"] == "public, max-age=31536000, immutable"


def test_gzip_when_brotli_is_not_accepted(dist_client):
    status, headers, body = raw_get(dist_client, "/assets/chunk-abc123.js", "gzip, br;q=0")
    assert status == 200 and headers["content-encoding"] == "gzip"
    assert gzip.decompress(body) == CHUNK
    assert headers["vary"] == "Accept-Encoding"


def test_identity_when_nothing_is_accepted(dist_client):
    status, headers, body = raw_get(dist_client, "/assets/chunk-abc123.js", "identity")
    assert status == 200 and "content-encoding" not in headers and body == CHUNK
    assert headers["vary"] == "Accept-Encoding"  # the answer still depends on the header


def test_index_and_service_worker_are_revalidated(dist_client):
    for path in ("/", "/index.html", "/history/3"):  # the SPA fallback is index.html too
        status, headers, body = raw_get(dist_client, path, "gzip")
        assert status == 200 and headers["cache-control"] == "no-cache", path
        assert headers["content-encoding"] == "gzip" and b"MOLADIS app" in gzip.decompress(body), path
        assert headers["content-type"].startswith("text/html"), path
    status, headers, _ = raw_get(dist_client, "/sw.js", "gzip, br")
    assert status == 200 and headers["cache-control"] == "no-cache"
    assert "content-encoding" not in headers and "vary" not in headers  # no copy was built
    status, headers, _ = raw_get(dist_client, "/icon.png", "gzip, br")
    assert status == 200 and headers["cache-control"] == "no-cache" and headers["content-type"] == "image/png"


def test_precompressed_copies_are_not_addressable(dist_client):
    assert dist_client.get("/assets/chunk-abc123.js.br").status_code == 404
    assert dist_client.get("/assets/chunk-abc123.js.gz").status_code == 404


@pytest.mark.parametrize(("header", "expected"), [
    ("gzip, deflate, br, zstd", {"gzip", "deflate", "br", "zstd"}),
    ("br;q=0, gzip;q=0.5", {"gzip"}),
    ("*", {"*", "br", "gzip"}),
    ("GZIP ; q=1.0", {"gzip"}),
    ("br;q=bogus", set()),
    ("", set()),
    (None, set()),
])
def test_accept_encoding_parsing(header, expected):
    assert accepted_encodings(header) == expected

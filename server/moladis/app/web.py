"""Serving the built web app (web/dist) beside the API, with SPA fallback to index.html.

The build writes a brotli (`.br`) and a gzip (`.gz`) copy beside each text file
(web/vite.config.ts); the copy the browser accepts is sent as it is, with its
`Content-Encoding`, so nothing is compressed per request. Hashed files under /assets/ never
change content and are cached for a year; everything else (index.html, sw.js, the manifest,
icons, the simulated capture) is revalidated on each use so a new deploy shows at once.
"""

from __future__ import annotations

import hashlib
import mimetypes
from dataclasses import dataclass
from email.utils import formatdate
from pathlib import Path

from fastapi import FastAPI, HTTPException, Request
from fastapi.responses import HTMLResponse, Response

PLACEHOLDER = """<!doctype html><html lang="en"><head><meta charset="utf-8"><title>MOLADIS</title></head>
<body style="font-family: system-ui, sans-serif; margin: 3rem">
<h1>MOLADIS server is running</h1>
<p>The web build is missing: expected <code>{dist}/index.html</code>. Build it with
<code>make setup</code> (or <code>cd web &amp;&amp; npx vite build</code>). The API is at
<a href="/api/docs">/api/docs</a>.</p></body></html>
"""

IMMUTABLE = "public, max-age=31536000, immutable"
REVALIDATE = "no-cache"
# Preferred first: brotli is about 15 % smaller than gzip on the plotly and three.js chunks.
ENCODINGS = (("br", ".br"), ("gzip", ".gz"))
PRECOMPRESSED_SUFFIXES = tuple(suffix for _, suffix in ENCODINGS)

mimetypes.add_type("application/manifest+json", ".webmanifest")


def accepted_encodings(header: str | None) -> set[str]:
    """Content codings an Accept-Encoding header allows (RFC 9110: `q=0` means "not this")."""
    accepted: set[str] = set()
    for item in (header or "").split(","):
        name, _, params = item.strip().partition(";")
        name = name.strip().lower()
        if not name:
            continue
        q = 1.0
        for param in params.split(";"):
            key, _, value = param.strip().partition("=")
            if key.strip().lower() == "q":
                try:
                    q = float(value)
                except ValueError:
                    q = 0.0
        if q > 0:
            accepted.add(name)
    if "*" in accepted:
        accepted.update(name for name, _ in ENCODINGS)
    return accepted


def cache_control(dist: Path, file: Path) -> str:
    return IMMUTABLE if file.is_relative_to(dist / "assets") else REVALIDATE


@dataclass(frozen=True)
class _Cached:
    stamp: tuple[int, int]  # (mtime_ns, size)
    body: bytes
    etag: str
    last_modified: str


_cache: dict[Path, _Cached] = {}


def _file_bytes(path: Path) -> _Cached:
    """The file's bytes, read once per change. Served from memory by an async route, a static
    file never waits for a worker thread (they may all be waiting on a stuck database: issue
    24, row 3); the build is a few megabytes."""
    st = path.stat()
    stamp = (st.st_mtime_ns, st.st_size)
    cached = _cache.get(path)
    if cached is None or cached.stamp != stamp:
        body = path.read_bytes()
        etag = '"' + hashlib.md5(f"{stamp[0]}-{stamp[1]}".encode(), usedforsecurity=False).hexdigest() + '"'
        cached = _Cached(stamp, body, etag, formatdate(st.st_mtime, usegmt=True))
        _cache[path] = cached
    return cached


def _file_response(path: Path, media_type: str, headers: dict[str, str], request: Request) -> Response:
    cached = _file_bytes(path)
    headers = {**headers, "ETag": cached.etag, "Last-Modified": cached.last_modified}
    if request.headers.get("if-none-match") == cached.etag:
        return Response(status_code=304, headers=headers)
    return Response(cached.body, media_type=media_type, headers=headers)


def static_response(dist: Path, file: Path, request: Request) -> Response:
    """`file` itself, or its precompressed copy when the browser accepts that coding."""
    headers = {"Cache-Control": cache_control(dist, file)}
    media_type = mimetypes.guess_type(file.name)[0] or "application/octet-stream"
    variants = [(coding, file.with_name(file.name + suffix)) for coding, suffix in ENCODINGS]
    variants = [(coding, path) for coding, path in variants if path.is_file()]
    if not variants:
        return _file_response(file, media_type, headers, request)
    headers["Vary"] = "Accept-Encoding"  # a cache must not hand a br body to a gzip-only client
    accepted = accepted_encodings(request.headers.get("accept-encoding"))
    for coding, path in variants:
        if coding in accepted:
            headers["Content-Encoding"] = coding
            return _file_response(path, media_type, headers, request)
    return _file_response(file, media_type, headers, request)


def _candidate(dist: Path, path: str) -> Path | None:
    """The file under dist a path names, or None (outside dist, a NUL byte, a name too long:
    issue 24 row 6, where `%00` answered 500)."""
    if "\x00" in path:
        return None
    try:
        candidate = (dist / path).resolve()
        return candidate if candidate.is_file() and candidate.is_relative_to(dist) else None
    except (OSError, ValueError):
        return None


def mount_web(app: FastAPI, dist: Path) -> None:
    dist = dist.resolve()

    @app.get("/{path:path}", include_in_schema=False)
    async def web_app(path: str, request: Request):  # noqa: ANN202 - async: no worker thread
        if path == "api" or path.startswith("api/"):
            raise HTTPException(404, "Not found")
        index = dist / "index.html"
        if not index.is_file():
            return HTMLResponse(PLACEHOLDER.format(dist=dist))
        candidate = _candidate(dist, path) if path else None
        if candidate is not None and not path.endswith(PRECOMPRESSED_SUFFIXES):
            return static_response(dist, candidate, request)
        if "\x00" in path or "." in Path(path).name:  # a missing asset: 404, not the app shell
            raise HTTPException(404, "Not found")
        return static_response(dist, index, request)

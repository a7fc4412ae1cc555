"""Serving the built web app (web/dist) beside the API, with SPA fallback to index.html.

The build writes a brotli (`.br`) and a gzip (`.gz`) copy beside each text file
(web/vite.config.ts); the copy the browser accepts is sent as it is, with its
`Content-Encoding`, so nothing is compressed per request. Hashed files under /assets/ never
change content and are cached for a year; everything else (index.html, sw.js, the manifest,
icons, the simulated capture) is revalidated on each use so a new deploy shows at once.
"""

from __future__ import annotations

import mimetypes
from pathlib import Path

from fastapi import FastAPI, HTTPException, Request
from fastapi.responses import FileResponse, HTMLResponse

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


def static_response(dist: Path, file: Path, request: Request) -> FileResponse:
    """`file` itself, or its precompressed copy when the browser accepts that coding."""
    headers = {"Cache-Control": cache_control(dist, file)}
    media_type = mimetypes.guess_type(file.name)[0] or "application/octet-stream"
    variants = [(coding, file.with_name(file.name + suffix)) for coding, suffix in ENCODINGS]
    variants = [(coding, path) for coding, path in variants if path.is_file()]
    if not variants:
        return FileResponse(file, media_type=media_type, headers=headers)
    headers["Vary"] = "Accept-Encoding"  # a cache must not hand a br body to a gzip-only client
    accepted = accepted_encodings(request.headers.get("accept-encoding"))
    for coding, path in variants:
        if coding in accepted:
            headers["Content-Encoding"] = coding
            return FileResponse(path, media_type=media_type, headers=headers)
    return FileResponse(file, media_type=media_type, headers=headers)


def mount_web(app: FastAPI, dist: Path) -> None:
    dist = dist.resolve()

    @app.get("/{path:path}", include_in_schema=False)
    def web_app(path: str, request: Request):  # noqa: ANN202
        if path == "api" or path.startswith("api/"):
            raise HTTPException(404, "Not found")
        index = dist / "index.html"
        if not index.is_file():
            return HTMLResponse(PLACEHOLDER.format(dist=dist))
        candidate = (dist / path).resolve()
        if path and candidate.is_file() and candidate.is_relative_to(dist) and not path.endswith(PRECOMPRESSED_SUFFIXES):
            return static_response(dist, candidate, request)
        if "." in Path(path).name:  # a missing asset: 404, not the app shell
            raise HTTPException(404, "Not found")
        return static_response(dist, index, request)

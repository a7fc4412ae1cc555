"""Serving the built web app (web/dist) beside the API, with SPA fallback to index.html."""

from __future__ import annotations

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
        if path and candidate.is_file() and candidate.is_relative_to(dist):
            return FileResponse(candidate)
        if "." in Path(path).name:  # a missing asset: 404, not the app shell
            raise HTTPException(404, "Not found")
        return FileResponse(index, headers={"Cache-Control": "no-cache"})

"""Security headers on every answer, and unexpected errors answered without closing the
connection (both as one pure-ASGI middleware, the outermost of the app's own).

CSP: the built web app loads its scripts and styles from its own origin (vite emits no inline
script); plotly sets inline `style` attributes, hence `style-src 'unsafe-inline'` (styles cannot
run code). The self-contained report inlines plotly.js and its figures, so its route sends its
own policy allowing exactly those scripts by hash (report.py); the API docs page loads Swagger
UI from a CDN and keeps FastAPI's page as it is, so it gets the other headers but no CSP.
"""

from __future__ import annotations

import logging

from starlette.datastructures import MutableHeaders
from starlette.responses import JSONResponse
from starlette.types import ASGIApp, Message, Receive, Scope, Send

log = logging.getLogger("moladis.app")

APP_CSP = (
    "default-src 'self'; script-src 'self'; style-src 'self' 'unsafe-inline'; img-src 'self' data: blob:; "
    "font-src 'self' data:; connect-src 'self'; worker-src 'self' blob:; manifest-src 'self'; "
    "object-src 'none'; base-uri 'self'; form-action 'self'; frame-ancestors 'none'"
)
COMMON_HEADERS = {
    "X-Content-Type-Options": "nosniff",
    "Referrer-Policy": "no-referrer",
    "X-Frame-Options": "DENY",
    "Cross-Origin-Opener-Policy": "same-origin",
}
HSTS = "max-age=31536000"  # only over HTTPS: a plain-http answer must not pin a host to TLS
NO_CSP_PATHS = ("/api/docs",)


class SecurityHeaders:
    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        path: str = scope.get("path", "")
        https = scope.get("scheme") == "https"
        api = path == "/api" or path.startswith("/api/")
        started = False

        async def send_with_headers(message: Message) -> None:
            nonlocal started
            if message["type"] == "http.response.start":
                started = True
                headers = MutableHeaders(scope=message)
                for name, value in COMMON_HEADERS.items():
                    headers.setdefault(name, value)
                if not path.startswith(NO_CSP_PATHS):
                    headers.setdefault("Content-Security-Policy", APP_CSP)
                if https:
                    headers.setdefault("Strict-Transport-Security", HSTS)
                if api:
                    # Answers carry a user's data (and the login body a token): no cache, the
                    # browser's or a shared one, keeps a copy (issue 24, row 13).
                    headers.setdefault("Cache-Control", "no-store")
            await send(message)

        try:
            await self.app(scope, receive, send_with_headers)
        except Exception:
            # Starlette's outermost error middleware would answer and then re-raise, and the
            # server closes a connection whose app raised: answer here and end normally, so a
            # keep-alive connection stays usable (issue 12, row 11). The trace goes to the log.
            log.exception("unhandled error on %s %s", scope.get("method"), path)
            if started:
                raise
            await JSONResponse({"detail": "Internal server error"}, status_code=500)(scope, receive, send_with_headers)

"""Request body limit: a JSON 413 naming the limit, before a large upload is read."""

from __future__ import annotations

import re

from starlette.exceptions import HTTPException
from starlette.responses import JSONResponse
from starlette.types import ASGIApp, Message, Receive, Scope, Send


def too_large_message(limit: int) -> str:
    return f"Upload too large: the limit is {limit} bytes"


class BodyTooLarge(HTTPException):
    """Raised from `receive`; FastAPI re-raises HTTPExceptions from body parsing, so the app's
    HTTPException handler answers it as JSON."""

    def __init__(self, limit: int) -> None:
        super().__init__(status_code=413, detail=too_large_message(limit))
        self.code = "body_too_large"


class BodySizeLimit:
    def __init__(self, app: ASGIApp, max_body_bytes: int,
                 larger: tuple[tuple[str, int], ...] = ()) -> None:
        self.app = app
        self.max_body_bytes = max_body_bytes
        # (path regex, limit) for routes that take bigger bodies and check them themselves
        # (a throw's video, issue 21).
        self.larger = tuple((re.compile(pattern), limit) for pattern, limit in larger)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        limit = self.max_body_bytes
        for pattern, bigger in self.larger:
            if pattern.match(scope.get("path", "")):
                limit = max(limit, bigger)
        for name, value in scope.get("headers", []):
            if name == b"content-length":
                try:
                    declared = int(value)
                except ValueError:
                    declared = 0
                if declared > limit:
                    await JSONResponse({"detail": too_large_message(limit), "code": "body_too_large"}, status_code=413)(scope, receive, send)
                    return
        seen = 0

        async def limited_receive() -> Message:
            nonlocal seen
            message = await receive()
            if message["type"] == "http.request":
                seen += len(message.get("body", b""))
                if seen > limit:
                    raise BodyTooLarge(limit)
            return message

        await self.app(scope, limited_receive, send)

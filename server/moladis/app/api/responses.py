"""JSON written once: for large, already-shaped payloads the routes skip FastAPI's second
validation pass (it costs more than the query). The route still declares `response_model`, so
the OpenAPI schema is right, and tests validate real responses against it."""

from __future__ import annotations

import json

from fastapi.responses import JSONResponse


class PrebuiltJSON(JSONResponse):
    """A JSONResponse (so OpenAPI shows the route's response_model) rendered compactly."""

    def render(self, content: object) -> bytes:
        return json.dumps(content, separators=(",", ":"), allow_nan=False).encode()

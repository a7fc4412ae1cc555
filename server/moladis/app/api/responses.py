"""JSON written once: for large, already-shaped payloads the routes skip FastAPI's second
validation pass (it costs more than the query). The route still declares `response_model`, so
the OpenAPI schema is right, and tests validate real responses against it."""

from __future__ import annotations

import orjson
from fastapi.responses import JSONResponse


class PrebuiltJSON(JSONResponse):
    """A JSONResponse (so OpenAPI shows the route's response_model) rendered by orjson: a
    1,000-throw trend (~110 kB) in 0.2 ms instead of the standard library's 3.2 ms (a sixth of
    the request; bench_cprofile.py). orjson writes NaN and infinities as null where json.dumps
    would refuse them; COUNTED keeps them out of every statistic, so none arrive here."""

    def render(self, content: object) -> bytes:
        return orjson.dumps(content, option=orjson.OPT_SERIALIZE_NUMPY)

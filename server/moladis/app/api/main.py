from __future__ import annotations

from fastapi import APIRouter

from moladis.app import schemas
from moladis.app.api.routes import athletes, auth, demo_info, devices, exports, health, media, sessions, squads, throws, users

# Documented once for every route, so the typed client knows the error body (main.py builds it).
ERRORS = {code: {"model": schemas.ErrorPublic, "description": text} for code, text in (
    (401, "Not logged in, or the token is invalid or expired"),
    (403, "Visible, but not yours to change"),
    (404, "Not found, or not visible to you"),
    (422, "Invalid request, or a capture log that does not decode (with code and offset)"),
)}
API_PREFIX = "/api"
# The modules' routes go straight into this one router, not as routers included in it: FastAPI
# (0.168) keeps an included router as a node that every request walks, matching each level twice
# (a match, then a handle that matches again), and 11 nested routers were a tenth of a small read's
# profile (issue 25 round 6). Each route already carries its module's prefix and tags (they are
# applied when the route is declared) and the modules' routers set nothing else; the app includes
# this router with API_PREFIX and ERRORS (main.py), so the OpenAPI document is the same
# (test_request_path.py compares it with the modules' routers included).
MODULES = (health, demo_info, auth, users, squads, athletes, sessions, devices, throws, media, exports)
api_router = APIRouter()
for module in MODULES:
    api_router.routes.extend(module.router.routes)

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
api_router = APIRouter(prefix="/api", responses=ERRORS)
for module in (health, demo_info, auth, users, squads, athletes, sessions, devices, throws, media, exports):
    api_router.include_router(module.router)

from __future__ import annotations

from fastapi import APIRouter

from moladis.app.api.routes import athletes, auth, devices, exports, health, sessions, squads, throws, users

api_router = APIRouter(prefix="/api")
for module in (health, auth, users, squads, athletes, sessions, devices, throws, exports):
    api_router.include_router(module.router)

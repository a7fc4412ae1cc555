from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Depends, HTTPException, Request
from fastapi.security import OAuth2PasswordRequestForm

from moladis.app import schemas
from moladis.app.api.deps import SessionDep, SettingsDep
from moladis.app.api.release import ReleasingRoute
from moladis.app.core.security import create_access_token
from moladis.app.crud.users import LoginThrottled, authenticate

router = APIRouter(route_class=ReleasingRoute, prefix="/auth", tags=["auth"])


@router.post("/token", responses={429: {"model": schemas.ErrorPublic, "description": "Too many failed logins"}})
def login(
    request: Request,
    form: Annotated[OAuth2PasswordRequestForm, Depends()],
    db: SessionDep,
    settings: SettingsDep,
) -> schemas.Token:
    """OAuth2 password flow: `username` is the email."""
    client_ip = request.client.host if request.client else "unknown"
    try:
        user = authenticate(
            db,
            email=form.username,
            password=form.password,
            client_ip=client_ip,
            max_attempts=settings.login_max_attempts,
            window_s=settings.login_window_s,
        )
    except LoginThrottled as exc:
        raise HTTPException(
            429, "Too many login attempts; try again later", headers={"Retry-After": str(exc.retry_after_s)}
        ) from None
    if user is None:
        raise HTTPException(401, "Incorrect email or password", headers={"WWW-Authenticate": "Bearer"})
    token = create_access_token(
        user_id=user.id, secret_key=settings.secret_key, expire_minutes=settings.token_expire_minutes
    )
    return schemas.Token(access_token=token, expires_in_s=settings.token_expire_minutes * 60)

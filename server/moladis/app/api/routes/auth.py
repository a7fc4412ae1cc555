from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Depends, HTTPException, Request, Response
from fastapi.security import OAuth2PasswordRequestForm

from moladis.app import schemas
from moladis.app.api.deps import SESSION_COOKIE, SessionDep, SettingsDep, TokenDep, request_token
from moladis.app.api.release import ReleasingRoute
from moladis.app.core.origin import require_same_site
from moladis.app.core.security import decode_access_token
from moladis.app.crud import logins
from moladis.app.crud.users import LoginThrottled, authenticate

router = APIRouter(route_class=ReleasingRoute, prefix="/auth", tags=["auth"])


def _set_session_cookie(request: Request, response: Response, token: str, max_age_s: int) -> None:
    """The web app's session: HttpOnly (page scripts never read it), SameSite=Strict (no
    cross-site request carries it), only under /api, Secure whenever the page came over HTTPS.
    It lives as long as the token, so a reload at the field, offline, keeps the login."""
    response.set_cookie(
        SESSION_COOKIE, token, max_age=max_age_s, path="/api", httponly=True, samesite="strict",
        secure=request.url.scheme == "https",
    )


CROSS_SITE = {403: {"model": schemas.ErrorPublic, "description": "Sent by a page of another site"}}


@router.post("/token", dependencies=[Depends(require_same_site)], responses={
    **CROSS_SITE, 429: {"model": schemas.ErrorPublic, "description": "Too many failed logins"}})
def login(
    request: Request,
    response: Response,
    form: Annotated[OAuth2PasswordRequestForm, Depends()],
    db: SessionDep,
    settings: SettingsDep,
) -> schemas.Token:
    """OAuth2 password flow: `username` is the email. The token comes in the body (API
    clients send it as a bearer token) and as the HttpOnly session cookie (the web app)."""
    # request.client.host is the peer, or the client a trusted proxy names (uvicorn's
    # forwarded_allow_ips): an untrusted X-Forwarded-For never reaches it.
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
    token = logins.issue_token(db, user=user, secret_key=settings.secret_key,
                               expire_minutes=settings.token_expire_minutes)
    _set_session_cookie(request, response, token, settings.token_expire_minutes * 60)
    return schemas.Token(access_token=token, expires_in_s=settings.token_expire_minutes * 60)


@router.post("/logout", status_code=204, dependencies=[Depends(require_same_site)], responses=CROSS_SITE)
def logout(request: Request, db: SessionDep, settings: SettingsDep, bearer: TokenDep) -> Response:
    """Ends the session on the server (the token, wherever it was kept, stops working) and the
    web app's cookie. Without a token or with a dead one it still clears the cookie."""
    token = bearer or request.cookies.get(SESSION_COOKIE)
    if token:
        if not bearer:
            request_token(request, None)  # a cookie-borne logout carries the CSRF header
        claims = decode_access_token(token, secret_key=settings.secret_key)
        if claims is not None:
            logins.end_session(db, claims=claims)
    response = Response(status_code=204)
    response.delete_cookie(SESSION_COOKIE, path="/api", httponly=True, samesite="strict",
                           secure=request.url.scheme == "https")
    return response

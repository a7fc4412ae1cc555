"""Refusing cross-site requests where a cookie is not what protects them (issue 24, row 2).

A login sets the session cookie, and a form on another site can post one as a top-level
navigation (SameSite=Strict does not stop a cookie being *set*): the victim's browser would be
logged in to the attacker's account, and its field throws sent there. A logout can be forced the
same way. Browsers say where a request comes from: `Sec-Fetch-Site` (Chrome 76+, Firefox 90+,
Safari 16.4+) and `Origin` (every browser on a cross-site POST). API clients send neither, and
are let through: without a browser there is no victim's cookie jar to write to.
"""

from __future__ import annotations

from urllib.parse import urlsplit

from fastapi import HTTPException, Request

# "none": the user typed it or followed a bookmark; nothing initiated it.
ALLOWED_FETCH_SITES = frozenset({"same-origin", "none"})


def cross_site_reason(request: Request, allowed_origins: tuple[str, ...] = ()) -> str | None:
    """Why the request is cross-site, or None. The Origin is compared with the Host the request
    was sent to (a proxy passes Host through; the scheme it terminates may differ), and with the
    configured CORS origins, which are this site's own front ends."""
    fetch_site = request.headers.get("sec-fetch-site")
    if fetch_site is not None and fetch_site.lower() not in ALLOWED_FETCH_SITES:
        return f"Sec-Fetch-Site is {fetch_site}"
    origin = request.headers.get("origin")
    if origin is None:
        return None
    if origin in allowed_origins:
        return None
    parts = urlsplit(origin)
    host = request.headers.get("host", "")
    if origin == "null" or parts.scheme not in ("http", "https") or not host or parts.netloc.lower() != host.lower():
        return f"Origin {origin} is not this site"
    return None


def require_same_site(request: Request) -> None:
    """A dependency: 403 naming what arrived for a cross-site request."""
    reason = cross_site_reason(request, request.app.state.settings.cors_origins)
    if reason is not None:
        raise HTTPException(403, f"Cross-site request refused: {reason}")

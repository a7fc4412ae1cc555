"""The demo logins, for the landing page of a demo install (issue 23: a first visit should say
how to start). Listed only while a demo login still has the published demo password: an install
whose admin changed it shows nothing, and no other password is ever sent."""

from __future__ import annotations

from fastapi import APIRouter
from sqlalchemy import select

from moladis.app import schemas
from moladis.app.api.deps import SessionDep
from moladis.app.api.release import ReleasingRoute
from moladis.app.core.security import verify_password
from moladis.app.demo import DEMO_ATHLETE_EMAIL, DEMO_EMAIL, DEMO_PASSWORD
from moladis.app.models import User

router = APIRouter(route_class=ReleasingRoute, tags=["health"])


@router.get("/demo/logins")
def demo_logins(db: SessionDep) -> schemas.DemoLogins:
    """The demo coach's and athlete's logins when this install has them (empty otherwise)."""
    users = db.scalars(select(User).where(User.email.in_((DEMO_EMAIL, DEMO_ATHLETE_EMAIL)), User.is_demo.is_(True),
                                          User.is_active.is_(True)).order_by(User.id)).all()
    return schemas.DemoLogins(logins=[
        schemas.DemoLogin(email=u.email, password=DEMO_PASSWORD, role=u.role)
        for u in users if verify_password(DEMO_PASSWORD, u.hashed_password)
    ])

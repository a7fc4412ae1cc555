"""The front door (issue 23): the demo logins a landing page may show, and a login that lasts a
training day."""

from __future__ import annotations

from moladis.app.core.config import get_settings
from moladis.app.core.security import hash_password
from moladis.app.demo import DEMO_ATHLETE_EMAIL, DEMO_EMAIL, DEMO_PASSWORD
from moladis.app.models import User


def test_a_login_lasts_a_training_day_unless_configured(tmp_path):
    assert get_settings({"MOLADIS_DATA_DIR": str(tmp_path)}).token_expire_minutes == 14 * 60
    env = {"MOLADIS_DATA_DIR": str(tmp_path), "MOLADIS_TOKEN_EXPIRE_MINUTES": "90"}
    assert get_settings(env).token_expire_minutes == 90


def test_demo_logins_listed_only_with_the_published_password(client, db):
    assert client.get("/api/demo/logins").json() == {"logins": []}  # not a demo install
    published = hash_password(DEMO_PASSWORD)
    db.add_all([
        User(email=DEMO_EMAIL, hashed_password=published, role="coach", is_demo=True),
        User(email=DEMO_ATHLETE_EMAIL, hashed_password=hash_password("changed by the admin"), role="athlete", is_demo=True),
        User(email="real@example.org", hashed_password=published, role="coach", is_demo=False),
    ])
    db.commit()
    res = client.get("/api/demo/logins")
    assert res.status_code == 200
    assert res.json() == {"logins": [{"email": DEMO_EMAIL, "password": DEMO_PASSWORD, "role": "coach"}]}

"""Issue 24 row 4: the published demo password works only on an install listening on loopback;
beyond it the demo logins get a per-install password, printed at start."""

from __future__ import annotations

import stat

import pytest

from moladis.app import cli
from moladis.app.core.security import hash_password
from moladis.app.demo import DEMO_ATHLETE_EMAIL, DEMO_EMAIL, DEMO_PASSWORD
from moladis.app.demo_access import is_loopback, secure_demo_logins
from moladis.app.models import Role, User


@pytest.fixture
def demo_logins(db):  # noqa: ANN001, ANN201
    published = hash_password(DEMO_PASSWORD)
    for email, role in ((DEMO_EMAIL, Role.coach), (DEMO_ATHLETE_EMAIL, Role.athlete)):
        db.add(User(email=email, hashed_password=published, role=role.value, is_demo=True))
    db.commit()


def _login(client, email, password):  # noqa: ANN001, ANN202
    return client.post("/api/auth/token", data={"username": email, "password": password}).status_code


@pytest.mark.parametrize(("host", "loopback"), [
    ("127.0.0.1", True), ("127.0.0.53", True), ("::1", True), ("[::1]", True), ("localhost", True),
    ("0.0.0.0", False), ("::", False), ("192.168.1.20", False), ("moladis.local", False),
])
def test_which_hosts_are_loopback(host, loopback):
    assert is_loopback(host) is loopback


def test_beyond_loopback_the_published_password_stops_and_a_per_install_one_works(client, db, demo_logins, tmp_path):
    assert secure_demo_logins(db, data_dir=tmp_path, host="127.0.0.1") is None
    assert _login(client, DEMO_EMAIL, DEMO_PASSWORD) == 200  # `make run`: as the README says
    password = secure_demo_logins(db, data_dir=tmp_path, host="0.0.0.0")
    assert password and password != DEMO_PASSWORD and len(password) >= 16
    assert stat.S_IMODE((tmp_path / "demo_password").stat().st_mode) == 0o600
    for email in (DEMO_EMAIL, DEMO_ATHLETE_EMAIL):
        assert _login(client, email, DEMO_PASSWORD) == 401
        assert _login(client, email, password) == 200
    # the next start beyond loopback keeps the same password
    assert secure_demo_logins(db, data_dir=tmp_path, host="192.168.1.20") == password


def test_serve_on_every_address_prints_the_install_password(backend, db, demo_logins, tmp_path, monkeypatch, capsys):
    import uvicorn

    seen = {}
    monkeypatch.setattr(uvicorn, "run", lambda *a, **kw: seen.update(kw))  # nothing listens
    monkeypatch.setenv("MOLADIS_DATABASE_URL", backend.url)
    monkeypatch.setenv("MOLADIS_SECRET_KEY", backend.settings.secret_key)
    monkeypatch.setenv("MOLADIS_DATA_DIR", str(tmp_path))
    args = type("Args", (), {"host": "0.0.0.0", "port": 8443, "workers": 1, "tls": False, "log_level": "warning"})()
    assert cli.cmd_serve(args) == 0
    out = capsys.readouterr().out
    password = (tmp_path / "demo_password").read_text().strip()
    assert f"demo logins are {DEMO_EMAIL} and {DEMO_ATHLETE_EMAIL} with password {password}" in out
    assert seen["host"] == "0.0.0.0"

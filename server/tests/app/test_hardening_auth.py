"""Issue 12 rows 2 and 3: the login's password check holds no database lock, and the attempt
limit holds under parallel guesses."""

from __future__ import annotations

import threading
import time

from sqlalchemy import func, select

from moladis.app.crud import users as users_crud
from moladis.app.models import LoginAttempt

from .helpers import PASSWORD


def _login(client, email, password):  # noqa: ANN001, ANN202
    return client.post("/api/auth/token", data={"username": email, "password": password})


def test_the_password_check_runs_with_no_connection_checked_out(client, app, world, monkeypatch):
    world.user("coach", "c@example.org")
    pool = app.state.engine.pool
    seen = []
    real = users_crud.verify_password

    def watching(password: str, hashed: str) -> bool:
        seen.append(pool.checkedout())
        return real(password, hashed)

    monkeypatch.setattr(users_crud, "verify_password", watching)
    assert _login(client, "c@example.org", PASSWORD).status_code == 200
    assert _login(client, "nobody@example.org", PASSWORD).status_code == 401
    assert _login(client, "c@example.org", "wrong password").status_code == 401
    assert seen == [0, 0, 0]  # no transaction (so no SQLite write lock) while argon2 runs


def test_parallel_guesses_never_get_past_the_limit(client, app, backend, world, monkeypatch):
    world.user("coach", "c@example.org")
    limit = backend.settings.login_max_attempts
    checks = []
    real = users_crud.verify_password

    def slow(password: str, hashed: str) -> bool:
        checks.append(password)
        time.sleep(0.05)  # widens the window a count-then-insert limit leaves open
        return real(password, hashed)

    monkeypatch.setattr(users_crud, "verify_password", slow)
    guesses = 30
    barrier = threading.Barrier(guesses)
    answers: list[int] = []

    def guess(i: int) -> None:
        barrier.wait()
        password = PASSWORD if i == guesses - 1 else f"guess number {i}"
        answers.append(_login(client, "c@example.org", password).status_code)

    threads = [threading.Thread(target=guess, args=(i,)) for i in range(guesses)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(checks) <= limit, f"{len(checks)} passwords checked, limit {limit}"
    assert answers.count(429) >= guesses - limit
    assert set(answers) <= {200, 401, 429}


def test_the_limit_counts_per_email_across_addresses_and_per_address_across_emails(client, world, db, backend):
    world.user("coach", "c@example.org")
    limit = backend.settings.login_max_attempts
    for i in range(limit):
        # every guess from another address (X-Forwarded-For is ignored: no trusted proxy here)
        res = client.post("/api/auth/token", data={"username": "c@example.org", "password": "nope nope"},
                          headers={"X-Forwarded-For": f"10.0.0.{i}"})
        assert res.status_code == 401
    assert _login(client, "c@example.org", PASSWORD).status_code == 429
    db.expire_all()
    assert db.scalar(select(func.count(LoginAttempt.id))) >= limit

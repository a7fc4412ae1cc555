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


def _parallel_guesses(client, guesses: int, right_one: int | None) -> list[int]:  # noqa: ANN001
    """`guesses` logins to c@example.org released at once; guess `right_one` has the password."""
    barrier = threading.Barrier(guesses)
    answers: list[int] = []

    def guess(i: int) -> None:
        barrier.wait()
        password = PASSWORD if i == right_one else f"guess number {i}"
        answers.append(_login(client, "c@example.org", password).status_code)

    threads = [threading.Thread(target=guess, args=(i,)) for i in range(guesses)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return answers


def _slow_checks(monkeypatch) -> list[float]:  # noqa: ANN001
    """The password check made slow (widening the window a count-then-insert limit leaves open);
    the monotonic time each check began."""
    began: list[float] = []
    real = users_crud.verify_password

    def slow(password: str, hashed: str) -> bool:
        began.append(time.monotonic())
        time.sleep(0.05)
        return real(password, hashed)

    monkeypatch.setattr(users_crud, "verify_password", slow)
    return began


def test_parallel_guesses_never_get_past_the_limit(client, app, backend, world, monkeypatch):
    world.user("coach", "c@example.org")
    limit = backend.settings.login_max_attempts
    checks = _slow_checks(monkeypatch)
    answers = _parallel_guesses(client, 30, right_one=None)
    assert len(checks) <= limit, f"{len(checks)} passwords checked, limit {limit}"
    assert answers.count(429) >= 30 - limit
    assert set(answers) <= {401, 429}


def test_a_right_guess_among_parallel_ones_forgives_only_after_it_is_recorded(client, app, backend, world,
                                                                            monkeypatch):
    """A success clears the pair's failures (the owner got in), but not while guesses of the pair
    are in flight: of the checks begun before the success is recorded, no more than the limit.
    One begun after it has a fresh budget by design; a thread the machine started late can be one
    (this test counted all checks together until it failed so, once, on a loaded CI machine)."""
    from moladis.app.crud import login_throttle

    world.user("coach", "c@example.org")
    limit = backend.settings.login_max_attempts
    checks = _slow_checks(monkeypatch)
    recorded: list[float] = []
    real_finish = login_throttle.finish

    def finish(db, *, attempt, succeeded):  # noqa: ANN001, ANN202
        if succeeded:  # before anything is cleared: a check begun earlier was admitted on the full count
            recorded.append(time.monotonic())
        real_finish(db, attempt=attempt, succeeded=succeeded)

    monkeypatch.setattr(login_throttle, "finish", finish)
    answers = _parallel_guesses(client, 30, right_one=29)
    before = [t for t in checks if not recorded or t < recorded[0]]
    assert len(before) <= limit, f"{len(before)} passwords checked before the success was recorded, limit {limit}"
    assert len(checks) <= 2 * limit, f"{len(checks)} passwords checked, at most two budgets of {limit}"
    assert answers.count(429) >= 30 - 2 * limit
    assert set(answers) <= {200, 401, 429}
    assert (200 in answers) == bool(recorded)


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


def test_a_success_keeps_the_pairs_failures_while_another_guess_of_the_pair_is_in_flight(db):
    """The guard the parallel test relies on, without threads: a success clears the pair's
    failures only when no other guess of the pair is being checked."""
    from moladis.app.crud import login_throttle as lt

    def begin():  # noqa: ANN202
        return lt.begin(db, email="c@example.org", client_ip="10.0.0.1", pair_free=5, window_s=3600)

    def failed() -> int:
        db.expire_all()
        return db.scalar(select(func.count(LoginAttempt.id)).where(LoginAttempt.outcome == lt.FAILED))

    lt.finish(db, attempt=begin(), succeeded=False)
    in_flight, right = begin(), begin()
    lt.finish(db, attempt=right, succeeded=True)
    assert failed() == 1  # kept: `in_flight` was still being checked
    lt.finish(db, attempt=in_flight, succeeded=False)
    assert failed() == 2
    lt.finish(db, attempt=begin(), succeeded=True)
    assert failed() == 0  # nothing in flight: forgiven

"""Issue 24 row 1: login throttling that stops guessing without handing strangers a lock-out.

The policy (crud/login_throttle.py, README "Login throttling"): only failed password checks
count; limits are keyed on (account, address), on the address and on the account; past its
free failures each key backs off 30 s, doubling to 15 min; a refused attempt is not recorded
and renews nothing; an address that has logged in to the account before is exempt from the
address and account keys. Every client address here is a label TestClient gives the request
(no traffic leaves the process); they are all loopback addresses.
"""

from __future__ import annotations

import datetime as dt

import pytest
from fastapi.testclient import TestClient

from moladis.app.crud import login_throttle
from moladis.app.crud import users as users_crud

from .helpers import PASSWORD


@pytest.fixture
def from_address(app, client):  # noqa: ANN001, ANN201 - `client` empties the tables afterwards
    clients: list[TestClient] = []

    def make(address: str) -> TestClient:
        c = TestClient(app, raise_server_exceptions=False, client=(address, 50000))
        clients.append(c)
        return c

    yield make
    for c in clients:
        c.close()


@pytest.fixture(autouse=True)
def quick_password_check(monkeypatch):  # noqa: ANN001, ANN201
    """argon2 costs about a second a check on this loaded machine; the policy is under test."""
    monkeypatch.setattr(users_crud, "verify_password", lambda password, _hashed: password == PASSWORD)


@pytest.fixture
def clock(monkeypatch):  # noqa: ANN001, ANN201
    """The throttle's clock, moved by the test."""

    class Clock:
        now = dt.datetime(2026, 12, 23, 12, 0, tzinfo=dt.UTC)

        def advance(self, seconds: float) -> None:
            self.now += dt.timedelta(seconds=seconds)

    c = Clock()
    monkeypatch.setattr(login_throttle, "clock", lambda: c.now)
    return c


def _login(c: TestClient, email: str, password: str):  # noqa: ANN202
    return c.post("/api/auth/token", data={"username": email, "password": password})


def test_a_stranger_failing_on_an_account_does_not_lock_its_owner_out(world, from_address, clock):
    world.user("coach", "victim@example.org")
    stranger, owner = from_address("127.0.0.2"), from_address("127.0.0.3")
    answers = [_login(stranger, "victim@example.org", f"guess {i}").status_code for i in range(12)]
    assert answers == [401] * 5 + [429] * 7, answers
    assert _login(owner, "victim@example.org", PASSWORD).status_code == 200
    # and the stranger is still held back
    assert _login(stranger, "victim@example.org", PASSWORD).status_code == 429


def test_back_off_grows_and_refused_attempts_do_not_renew_it(world, from_address, clock):
    world.user("coach", "c@example.org")
    guesser = from_address("127.0.0.2")
    for i in range(5):
        assert _login(guesser, "c@example.org", f"guess {i}").status_code == 401
    waits = []
    for round_ in range(4):
        refused = _login(guesser, "c@example.org", "again")
        assert refused.status_code == 429, refused.text
        wait_s = int(refused.headers["Retry-After"])
        waits.append(wait_s)
        for _ in range(20):  # hammering while refused changes nothing
            clock.advance(wait_s / 40)
            assert _login(guesser, "c@example.org", "again").status_code == 429
        clock.advance(wait_s / 2 + 1)
        assert _login(guesser, "c@example.org", f"late guess {round_}").status_code == 401
    assert waits == [30, 60, 120, 240], waits
    clock.advance(login_throttle.MAX_BACKOFF_S + 1)
    assert _login(guesser, "c@example.org", PASSWORD).status_code == 200


def test_a_shared_address_keeps_letting_in_those_who_logged_in_from_it(world, from_address, clock):
    world.user("athlete", "known@example.org")
    world.user("athlete", "new@example.org")
    club_wifi = from_address("127.0.0.4")
    assert _login(club_wifi, "known@example.org", PASSWORD).status_code == 200
    clock.advance(3600)
    # someone on the same network guesses across many accounts
    for i in range(login_throttle.ADDRESS_FREE_FAILURES):
        assert _login(club_wifi, f"someone{i}@example.org", "guess").status_code == 401
    assert _login(club_wifi, "someone-else@example.org", "guess").status_code == 429
    assert _login(club_wifi, "known@example.org", PASSWORD).status_code == 200
    # a login never made from this address waits: the address limit still stops the guesser
    assert _login(club_wifi, "new@example.org", PASSWORD).status_code == 429
    # and from anywhere else it is not held back at all
    assert _login(from_address("127.0.0.5"), "new@example.org", PASSWORD).status_code == 200


def test_guessing_one_account_from_many_addresses_is_slowed_but_its_owner_gets_in(world, from_address, clock):
    world.user("coach", "c@example.org")
    home = from_address("127.0.1.1")
    assert _login(home, "c@example.org", PASSWORD).status_code == 200
    for i in range(login_throttle.ACCOUNT_FREE_FAILURES):
        assert _login(from_address(f"127.0.2.{i + 1}"), "c@example.org", "guess").status_code == 401
    assert _login(from_address("127.0.3.1"), "c@example.org", "guess").status_code == 429
    assert _login(home, "c@example.org", PASSWORD).status_code == 200


def test_ipv6_addresses_of_one_network_count_as_one_address():
    a = login_throttle.address_key("2001:db8:1:2::10")
    b = login_throttle.address_key("2001:db8:1:2:ffff::1")
    assert a == b == "2001:db8:1:2::/64"
    assert login_throttle.address_key("127.0.0.1") == "127.0.0.1"
    assert login_throttle.address_key("testclient") == "testclient"  # not an address: kept as it is


def test_back_off_schedule_says_its_numbers():
    assert [login_throttle.backoff_s(n, free=5) for n in range(4, 13)] == [
        0, 30, 60, 120, 240, 480, 900, 900, 900]

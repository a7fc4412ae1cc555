"""Issue 24 row 11: throws a device can vouch for (SPEC 13). A coach binds a wristband (the page
makes a secret, the server stores it sealed and answers its key_id); the device signs each
capture; uploads are verified, refused when the HMAC is wrong, and unverified ones are shown as
such and kept off the board and bests unless the coach includes them."""

from __future__ import annotations

import base64

import pytest
from sqlalchemy import func, select

from moladis.app.crud import device_keys
from moladis.app.models import DeviceKey, Throw
from moladis.frames import decode_capture_log, encode_capture_log, sign

from .helpers import new_throw_id, upload_body

SECRET = bytes(range(7, 39))
OTHER = bytes(range(100, 132))
BLE = {1: "c0ffee000001", 2: "c0ffee000002"}  # the conftest's simulated captures' device ids


def signed(log: bytes, secret: bytes, key_id: int, chunk: int = 242) -> bytes:
    return encode_capture_log(sign(decode_capture_log(log), secret, key_id), chunk)


@pytest.fixture
def bound(client, world):  # noqa: ANN201
    """A coach, a squad with Ana (who has a login) and Bo, and device 1 bound with SECRET as key 1."""
    coach = world.user("coach")
    squad = world.squad(coach, "Throwers")
    ana_login = world.user("athlete")
    ana = world.athlete(squad, "Ana", login=ana_login)
    bo = world.athlete(squad, "Bo")
    device = client.post("/api/devices", json={"ble_id": BLE[1], "name": "wrist 1"}, headers=coach.headers)
    assert device.status_code == 201, device.text
    key = client.post(f"/api/devices/{device.json()['id']}/keys", json={"secret_hex": SECRET.hex()},
                      headers=coach.headers)
    assert key.status_code == 201, key.text
    assert key.json()["key_id"] == 1 and "secret" not in str(key.json())
    return coach, squad, ana_login, ana, bo, device.json()["id"]


def test_a_capture_signed_by_a_bound_device_is_verified(client, db, bound, simulated):
    coach, _squad, _login, ana, _bo, device_id = bound
    res = client.post("/api/throws", json=upload_body(ana.id, signed(simulated[1], SECRET, 1, chunk=18)),
                      headers=coach.headers)
    assert res.status_code == 201, res.text
    assert res.json()["verification"] == "verified"
    listed = client.get(f"/api/devices/{device_id}/keys", headers=coach.headers).json()
    assert [k["key_id"] for k in listed] == [1] and all(set(k) == {"device_id", "key_id", "created_at"} for k in listed)
    # sealed at rest: the database row does not hold the secret's bytes
    sealed = db.scalars(select(DeviceKey.secret_sealed)).one()
    assert SECRET not in sealed and SECRET.hex().encode() not in sealed and len(sealed) == 12 + 32 + 16


def test_a_bad_hmac_is_refused_saying_what_was_expected_and_what_arrived_and_nothing_is_stored(
        client, db, bound, simulated):
    coach, _squad, _login, ana, _bo, _device = bound
    forged = signed(simulated[1], OTHER, 1)
    carried = decode_capture_log(forged).signature.hmac.hex()
    right = decode_capture_log(signed(simulated[1], SECRET, 1)).signature.hmac.hex()
    throw_id = new_throw_id()
    res = client.post("/api/throws", json=upload_body(ana.id, forged, id=throw_id), headers=coach.headers)
    assert res.status_code == 422, res.text
    body = res.json()
    assert body["code"] == "signature_mismatch"
    assert f"device {BLE[1]}'s key 1" in body["detail"] and carried in body["detail"]
    assert "Nothing was stored" in body["detail"]
    # the right HMAC is never echoed: the route must not sign captures for whoever asks
    assert right not in res.text
    assert db.scalar(select(func.count()).select_from(Throw)) == 0
    # nothing half-written: the same id with the genuine capture is a first upload
    ok = client.post("/api/throws", json=upload_body(ana.id, signed(simulated[1], SECRET, 1), id=throw_id),
                     headers=coach.headers)
    assert ok.status_code == 201 and ok.json()["verification"] == "verified", ok.text


def test_a_sample_changed_after_signing_is_refused(client, bound, simulated):
    coach, _squad, _login, ana, _bo, _device = bound
    session = sign(decode_capture_log(simulated[1]), SECRET, 1)
    session.raw[10] = (session.raw[10][0], 32000, *session.raw[10][2:])  # re-encoded with a fresh CRC
    res = client.post("/api/throws", json=upload_body(ana.id, encode_capture_log(session)), headers=coach.headers)
    assert res.status_code == 422 and res.json()["code"] == "signature_mismatch", res.text


def test_signed_uploads_stay_idempotent(client, db, bound, simulated):
    coach, _squad, _login, ana, _bo, _device = bound
    body = upload_body(ana.id, signed(simulated[1], SECRET, 1))
    first = client.post("/api/throws", json=body, headers=coach.headers)
    again = client.post("/api/throws", json=body, headers=coach.headers)
    assert (first.status_code, again.status_code) == (201, 200), (first.text, again.text)
    assert first.json()["id"] == again.json()["id"] and again.json()["verification"] == "verified"
    assert db.scalar(select(func.count()).select_from(Throw)) == 1


def test_an_athletes_unverified_throw_stays_off_the_board_until_the_coach_includes_it(client, bound, simulated):
    coach, squad, ana_login, ana, bo, _device = bound
    # Ana sends an unsigned capture from her own login (a file, a simulator); Bo's is signed.
    mine = client.post("/api/throws", json=upload_body(ana.id, simulated[2]), headers=ana_login.headers)
    theirs = client.post("/api/throws", json=upload_body(bo.id, signed(simulated[1], SECRET, 1)),
                         headers=coach.headers)
    assert mine.status_code == 201 and theirs.status_code == 201, (mine.text, theirs.text)
    assert (mine.json()["verification"], mine.json()["include_unverified"]) == ("unsigned", False)
    board = client.get(f"/api/squads/{squad.id}/comparison", headers=coach.headers).json()
    assert [e["athlete_id"] for e in board["leaderboard"]] == [bo.id]
    trends = client.get(f"/api/athletes/{ana.id}/trends", headers=coach.headers).json()
    assert trends["per_throw"] == [] and trends["personal_best"] is None
    # still in her history, marked
    history = client.get(f"/api/throws?athlete_id={ana.id}", headers=ana_login.headers).json()
    assert [(t["id"], t["verification"]) for t in history] == [(mine.json()["id"], "unsigned")]

    # the athlete cannot include her own throw; her coach can
    own = client.patch(f"/api/throws/{mine.json()['id']}", json={"include_unverified": True},
                       headers=ana_login.headers)
    assert own.status_code in (403, 404), own.text
    inc = client.patch(f"/api/throws/{mine.json()['id']}", json={"include_unverified": True}, headers=coach.headers)
    assert inc.status_code == 200 and inc.json()["include_unverified"] is True, inc.text
    board = client.get(f"/api/squads/{squad.id}/comparison", headers=coach.headers).json()
    assert {e["athlete_id"] for e in board["leaderboard"]} == {ana.id, bo.id}
    trends = client.get(f"/api/athletes/{ana.id}/trends", headers=coach.headers).json()
    assert trends["personal_best"]["throw_id"] == mine.json()["id"]
    out = client.patch(f"/api/throws/{mine.json()['id']}", json={"include_unverified": False}, headers=coach.headers)
    assert out.status_code == 200
    board = client.get(f"/api/squads/{squad.id}/comparison", headers=coach.headers).json()
    assert [e["athlete_id"] for e in board["leaderboard"]] == [bo.id]


def test_a_signature_with_a_key_the_server_does_not_hold_is_stored_unverified(client, bound, simulated):
    coach, squad, ana_login, ana, _bo, _device = bound
    unknown = client.post("/api/throws", json=upload_body(ana.id, signed(simulated[1], OTHER, 7)),
                          headers=ana_login.headers)
    unbound = client.post("/api/throws", json=upload_body(ana.id, signed(simulated[2], OTHER, 1)),
                          headers=ana_login.headers)  # device 2 was never bound
    assert unknown.status_code == 201 and unbound.status_code == 201, (unknown.text, unbound.text)
    assert unknown.json()["verification"] == unbound.json()["verification"] == "unknown_key"
    board = client.get(f"/api/squads/{squad.id}/comparison", headers=coach.headers).json()
    assert board["leaderboard"] == []


def test_a_coachs_own_unsigned_upload_counts_as_included(client, bound, simulated):
    coach, squad, _login, ana, _bo, _device = bound
    res = client.post("/api/throws", json=upload_body(ana.id, simulated[3]), headers=coach.headers)
    assert res.status_code == 201
    assert (res.json()["verification"], res.json()["include_unverified"]) == ("unsigned", True)
    board = client.get(f"/api/squads/{squad.id}/comparison", headers=coach.headers).json()
    assert [e["athlete_id"] for e in board["leaderboard"]] == [ana.id]


def test_only_the_devices_owner_gives_it_a_key(client, world, bound):
    _coach, _squad, ana_login, _ana, _bo, device_id = bound
    stranger = world.user("coach")
    res = client.post(f"/api/devices/{device_id}/keys", json={"secret_hex": OTHER.hex()}, headers=stranger.headers)
    assert res.status_code in (403, 404), res.text
    res = client.post(f"/api/devices/{device_id}/keys", json={"secret_hex": OTHER.hex()}, headers=ana_login.headers)
    assert res.status_code in (403, 404), res.text


@pytest.mark.parametrize("secret_hex,says", [("ab" * 31, "64"), ("zz" * 32, "pattern"), ("00" * 32, "all zeros")])
def test_a_malformed_secret_is_refused_naming_what_was_expected(client, bound, secret_hex, says):
    coach, _squad, _login, _ana, _bo, device_id = bound
    res = client.post(f"/api/devices/{device_id}/keys", json={"secret_hex": secret_hex}, headers=coach.headers)
    assert res.status_code == 422 and says in res.text, res.text


def test_a_second_key_gets_the_next_number_and_both_verify(client, bound, simulated):
    coach, _squad, _login, ana, _bo, device_id = bound
    res = client.post(f"/api/devices/{device_id}/keys", json={"secret_hex": OTHER.hex()}, headers=coach.headers)
    assert res.status_code == 201 and res.json()["key_id"] == 2
    for key_id, secret, seed in ((1, SECRET, 1), (2, OTHER, 2)):
        log = signed(simulated[seed], secret, key_id)
        # device 2's capture names device 2: re-sign device 1's capture under key 2 instead
        if seed == 2:
            log = signed(simulated[1], secret, key_id, chunk=100)
        up = client.post("/api/throws", json=upload_body(ana.id, log), headers=coach.headers)
        assert up.status_code == 201 and up.json()["verification"] == "verified", up.text


def test_sealed_secrets_open_only_for_their_own_device_key_and_install():
    sealed = device_keys.seal("install secret", BLE[1], 1, SECRET)
    assert device_keys.unseal("install secret", BLE[1], 1, sealed) == SECRET
    assert device_keys.unseal("install secret", BLE[2], 1, sealed) is None
    assert device_keys.unseal("install secret", BLE[1], 2, sealed) is None
    assert device_keys.unseal("another install", BLE[1], 1, sealed) is None
    assert base64.b64encode(SECRET) not in base64.b64encode(sealed)


def test_the_login_window_default_is_the_documented_hour():
    """Issue 24 (README): the documented policy counts failures for an hour (ASVS 2.2.1); the
    environment fallback said 300 s while the settings default and both READMEs said 3600."""
    from moladis.app.core.config import Settings, get_settings

    from .helpers import SECRET

    assert get_settings({"MOLADIS_SECRET_KEY": SECRET}).login_window_s == 3600
    assert Settings.__dataclass_fields__["login_window_s"].default == 3600
    assert get_settings({"MOLADIS_SECRET_KEY": SECRET, "MOLADIS_LOGIN_WINDOW_S": "900"}).login_window_s == 900

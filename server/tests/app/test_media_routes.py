"""Issue 21: a throw's clip over HTTP, on SQLite and PostgreSQL (the `client` fixture)."""

from __future__ import annotations

import dataclasses
import random

import pytest
from fastapi.testclient import TestClient

from moladis.app.main import create_app
from moladis.app.media.config import MediaSettings
from moladis.app.media.store import S3MediaStore

from .helpers import upload_body
from .media_fixtures import s3_client, s3_server  # noqa: F401 (fixture)

_RNG = random.Random(2121)
# The first bytes are what the server sniffs: an EBML header (WebM), an `ftyp` box (MP4).
WEBM = b"\x1a\x45\xdf\xa3" + _RNG.randbytes(50_000)
MP4 = b"\x00\x00\x00\x18ftypisom" + _RNG.randbytes(20_000)
META = {"offset_s": "-1.25", "duration_s": "6.5", "width": "1280", "height": "720", "frame_rate_hz": "30"}


@pytest.fixture
def team(client, world, simulated):  # noqa: ANN001, ANN201
    coach = world.user("coach")
    login = world.user("athlete", created_by=coach)
    athlete = world.athlete(world.squad(coach), "Ana", login=login)
    res = client.post("/api/throws", json=upload_body(athlete.id, simulated[1]), headers=coach.headers)
    assert res.status_code == 201, res.text
    other = world.user("coach")
    other_login = world.user("athlete", created_by=other)
    world.athlete(world.squad(other), "Bea", login=other_login)
    return {"coach": coach, "athlete": login, "other_coach": other, "other_athlete": other_login,
            "throw_id": res.json()["id"]}


def put_video(client, team, data=WEBM, content_type="video/webm", who="coach", **params):  # noqa: ANN001, ANN201
    return client.put(f"/api/throws/{team['throw_id']}/video", content=data, params={**META, **params},
                      headers={**team[who].headers, "Content-Type": content_type})


def test_upload_is_idempotent_and_keeps_the_first_clip(client, team):  # noqa: ANN001
    first = put_video(client, team)
    assert first.status_code == 201, first.text
    body = first.json()
    assert body["size_bytes"] == len(WEBM) and body["offset_s"] == -1.25 and body["content_type"] == "video/webm"
    again = put_video(client, team)
    assert again.status_code == 200 and again.json()["sha256"] == body["sha256"]
    other = put_video(client, team, data=MP4, content_type="video/mp4")
    assert other.status_code == 409 and other.json()["detail"] == "This throw already has a different video"
    meta = client.get(f"/api/throws/{team['throw_id']}/videos", headers=team["athlete"].headers)
    assert meta.status_code == 200 and [m["sha256"] for m in meta.json()] == [body["sha256"]] and meta.json()[0]["width"] == 1280
    whole = client.get(f"/api/throws/{team['throw_id']}/video", headers=team["coach"].headers)
    assert whole.content == WEBM  # still the first clip


def test_range_requests_seek(client, team):  # noqa: ANN001
    assert put_video(client, team).status_code == 201
    url = f"/api/throws/{team['throw_id']}/video"
    headers = team["athlete"].headers
    whole = client.get(url, headers={**headers, "Accept-Encoding": "gzip"})
    assert whole.status_code == 200 and whole.headers["accept-ranges"] == "bytes"
    assert "content-encoding" not in whole.headers  # gzip would break every byte offset
    assert whole.content == WEBM and whole.headers["content-type"] == "video/webm"
    part = client.get(url, headers={**headers, "Range": "bytes=1000-1999"})
    assert part.status_code == 206, part.text
    assert part.headers["content-range"] == f"bytes 1000-1999/{len(WEBM)}"
    assert part.content == WEBM[1000:2000] and part.headers["content-length"] == "1000"
    tail = client.get(url, headers={**headers, "Range": "bytes=-100"})
    assert tail.status_code == 206 and tail.content == WEBM[-100:]
    open_end = client.get(url, headers={**headers, "Range": f"bytes={len(WEBM) - 10}-"})
    assert open_end.status_code == 206 and open_end.content == WEBM[-10:]
    past = client.get(url, headers={**headers, "Range": f"bytes={len(WEBM)}-"})
    assert past.status_code == 416 and past.headers["content-range"] == f"bytes */{len(WEBM)}"
    stale = client.get(url, headers={**headers, "Range": "bytes=0-9", "If-Range": '"another-version"'})
    assert stale.status_code == 200 and stale.content == WEBM
    head = client.head(url, headers={**headers, "Range": "bytes=0-9"})
    assert head.status_code == 206 and head.headers["content-length"] == "10" and head.content == b""


def test_another_coach_or_athlete_gets_404(client, team):  # noqa: ANN001
    assert put_video(client, team).status_code == 201
    url = f"/api/throws/{team['throw_id']}/video"
    for who in ("other_coach", "other_athlete"):
        for path in (url, url + "s"):
            res = client.get(path, headers={**team[who].headers, "Range": "bytes=0-10"})
            assert res.status_code == 404 and res.json()["detail"] == "Throw not found", (who, path, res.text)
        res = put_video(client, team, data=MP4, content_type="video/mp4", who=who)
        assert res.status_code == 404 and res.json()["detail"] == "Throw not found"
    assert client.get(url).status_code == 401


def test_the_athlete_may_watch_but_not_upload(client, team):  # noqa: ANN001
    res = put_video(client, team, who="athlete")
    assert res.status_code == 403
    assert res.json()["detail"] == "Only the throw's uploader or its athlete's coach may add its video"


def test_a_throw_without_video(client, team):  # noqa: ANN001
    res = client.get(f"/api/throws/{team['throw_id']}/video", headers=team["coach"].headers)
    assert res.status_code == 404 and res.json()["detail"] == "Video not found"
    listed = client.get(f"/api/throws/{team['throw_id']}/videos", headers=team["coach"].headers)
    assert listed.status_code == 200 and listed.json() == []
    detail = client.get(f"/api/throws/{team['throw_id']}", headers=team["coach"].headers)
    assert detail.status_code == 200  # the throw itself is untouched


@pytest.mark.parametrize(("data", "content_type", "code"), [
    (WEBM, "text/plain", "unsupported_video_type"),
    (WEBM, "video/quicktime", "unsupported_video_type"),
    (MP4, "video/webm", "video_content_mismatch"),
    (b"<html>not a video</html>", "video/mp4", "video_content_mismatch"),
])
def test_wrong_types_are_415_with_a_code(client, team, data, content_type, code):  # noqa: ANN001
    res = put_video(client, team, data=data, content_type=content_type)
    assert res.status_code == 415 and res.json()["code"] == code, res.text
    assert client.get(f"/api/throws/{team['throw_id']}/videos", headers=team["coach"].headers).json() == []


def test_mismatch_names_what_arrived(client, team):  # noqa: ANN001
    res = put_video(client, team, data=MP4, content_type="video/webm")
    assert res.json()["detail"] == f"The bytes are not video/webm: its first bytes are {MP4[:8].hex()} (video/mp4)"


def test_bigger_than_the_json_limit_is_fine_past_the_video_limit_413(client, team, backend):  # noqa: ANN001
    big = b"\x1a\x45\xdf\xa3" + bytes(2_000_000)  # twice the suite's MOLADIS_MAX_UPLOAD_BYTES
    assert put_video(client, team, data=big).status_code == 201
    small = dataclasses.replace(backend.settings, media=MediaSettings(max_video_bytes=4096))
    with TestClient(create_app(small), raise_server_exceptions=False) as c:
        res = put_video(c, team, data=MP4, content_type="video/mp4")
        assert res.status_code == 413, res.text
        assert res.json() == {"detail": f"Video too large: the limit is 4096 bytes, got {len(MP4)}", "code": "video_too_large"}


def test_deleted_with_its_throw(client, team, app):  # noqa: ANN001
    assert put_video(client, team).status_code == 201
    key = client.app.state.media_store
    meta = client.get(f"/api/throws/{team['throw_id']}/videos", headers=team["coach"].headers).json()[0]
    stored = f"throws/{team['throw_id']}/{meta['sha256'][:16]}.webm"
    assert key.size(stored) == len(WEBM)
    assert client.delete(f"/api/throws/{team['throw_id']}", headers=team["coach"].headers).status_code == 204
    assert key.size(stored) is None
    res = client.get(f"/api/throws/{team['throw_id']}/video", headers=team["coach"].headers)
    assert res.status_code == 404 and res.json()["detail"] == "Throw not found"


def test_the_s3_store_behind_the_routes(client, team, s3_server):  # noqa: ANN001, F811
    s3 = s3_client(s3_server)
    s3.create_bucket(Bucket="moladis-routes")
    saved = client.app.state.media_store
    client.app.state.media_store = S3MediaStore(s3, "moladis-routes", prefix="media")
    try:
        assert put_video(client, team).status_code == 201
        keys = [o["Key"] for o in s3.list_objects_v2(Bucket="moladis-routes")["Contents"]]
        assert len(keys) == 1 and keys[0].startswith(f"media/throws/{team['throw_id']}/")
        part = client.get(f"/api/throws/{team['throw_id']}/video", headers={**team["athlete"].headers, "Range": "bytes=5-14"})
        assert part.status_code == 206 and part.content == WEBM[5:15]
        assert client.delete(f"/api/throws/{team['throw_id']}", headers=team["coach"].headers).status_code == 204
        assert s3.list_objects_v2(Bucket="moladis-routes").get("KeyCount") == 0
    finally:
        client.app.state.media_store = saved
        s3.delete_bucket(Bucket="moladis-routes")

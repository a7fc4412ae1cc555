"""API answers are gzip-compressed when the client accepts it; small ones and clients that do
not ask stay plain."""

from __future__ import annotations

import gzip

from .helpers import upload_body


def test_throw_detail_is_gzipped_for_a_client_that_accepts_it(client, world, simulated):
    coach = world.user("coach")
    athlete = world.athlete(world.squad(coach), "Ana")
    res = client.post("/api/throws", json=upload_body(athlete.id, simulated[1]), headers=coach.headers)
    assert res.status_code == 201, res.text
    path = f"/api/throws/{res.json()['id']}"

    plain = client.get(path, headers={**coach.headers, "Accept-Encoding": "identity"})
    assert plain.status_code == 200 and "content-encoding" not in plain.headers
    plain_bytes = len(plain.content)

    # Read the raw wire bytes: httpx would otherwise decode them for us.
    with client.stream("GET", path, headers={**coach.headers, "Accept-Encoding": "gzip"}) as zipped:
        assert zipped.headers["content-encoding"] == "gzip"
        assert "accept-encoding" in zipped.headers["vary"].lower()
        wire = b"".join(zipped.iter_raw())
    assert gzip.decompress(wire) == plain.content
    assert len(wire) < plain_bytes / 2, f"{len(wire)} B gzipped vs {plain_bytes} B plain"


def test_a_small_answer_stays_plain(client):
    res = client.get("/api/health", headers={"Accept-Encoding": "gzip"})
    assert res.status_code == 200 and "content-encoding" not in res.headers


def test_a_mid_sized_answer_is_not_worth_compressing(client, world):
    """Issue 25: gzip only where it pays; a board of a few kB goes plain (it cost more CPU than
    the bytes it saved). Failed on 8b03058, which compressed everything over 1 kB at level 6."""
    from moladis.app.main import GZIP_MIN_BYTES

    from .helpers import add_metric_rows
    import datetime as dt

    coach = world.user("coach")
    squad = world.squad(coach)
    for i in range(8):
        athlete = world.athlete(squad, f"Athlete {i}")
        add_metric_rows(world.db, athlete, [(dt.datetime(2026, 9, 1, tzinfo=dt.UTC), 1.0, 18.0 + i)])
    res = client.get(f"/api/squads/{squad.id}/comparison", headers={**coach.headers, "Accept-Encoding": "gzip"})
    assert res.status_code == 200
    assert 1024 < len(res.content) < GZIP_MIN_BYTES, len(res.content)
    assert "content-encoding" not in res.headers


def _gzip_app_answers(body_parts: list[bytes], accept: str) -> tuple[dict, bytes]:
    """ApiGzip around an app sending `body_parts` (more than one: a streaming answer); the
    headers and wire bytes the client gets."""
    import asyncio

    from moladis.app.main import ApiGzip

    async def app(scope, receive, send):  # noqa: ANN001, ANN202
        await send({"type": "http.response.start", "status": 200,
                    "headers": [(b"content-type", b"application/json")]})
        for i, part in enumerate(body_parts):
            await send({"type": "http.response.body", "body": part, "more_body": i < len(body_parts) - 1})

    sent: list[dict] = []

    async def send(message):  # noqa: ANN001, ANN202
        sent.append(message)

    async def receive():  # noqa: ANN202
        return {"type": "http.request", "body": b"", "more_body": False}

    scope = {"type": "http", "path": "/api/x", "method": "GET", "headers": [(b"accept-encoding", accept.encode())]}
    asyncio.run(ApiGzip(app)(scope, receive, send))
    headers = {k.decode(): v.decode() for k, v in sent[0]["headers"]}
    return headers, b"".join(m.get("body", b"") for m in sent[1:])


def test_the_api_gzip_is_standard_gzip_inline_and_streamed():
    """Issue 25 round 4: ISA-L writes the gzip (a quarter of zlib's CPU); any gzip reader must
    read it, for a body compressed inline (16-128 kB), and for a streamed one (sync flushes)."""
    import json

    body = json.dumps([{"id": i, "speed_mps": 18.0 + i / 997} for i in range(2500)]).encode()
    assert 16 * 1024 < len(body) < 128 * 1024
    headers, wire = _gzip_app_answers([body], "gzip")
    assert headers["content-encoding"] == "gzip" and headers["content-length"] == str(len(wire))
    assert gzip.decompress(wire) == body and len(wire) < len(body) / 3
    headers, wire = _gzip_app_answers([body[:20_000], body[20_000:40_000], body[40_000:]], "gzip")
    assert headers["content-encoding"] == "gzip" and gzip.decompress(wire) == body
    headers, wire = _gzip_app_answers([body], "identity")
    assert "content-encoding" not in headers and wire == body

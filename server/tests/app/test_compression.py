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

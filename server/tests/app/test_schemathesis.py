"""Issue 12 build 9: schemathesis over every operation of the OpenAPI document, authenticated as a
coach and as an athlete, on SQLite and on PostgreSQL (the `backend` fixture): 0 server errors.

Bounded so the suite stays a few minutes on 2 cores: MOLADIS_SCHEMATHESIS_EXAMPLES generated
requests per operation (default 15, each sent as the athlete and then as the coach; the
generator's edge cases come early: huge integers, odd dates, long strings, bad base64). The
database holds a squad, two athletes (one with a login), a session and a real throw with its
device, so small generated ids often hit real rows, not only 404s. Schemathesis's pytest plugin
does not run under pytest 9 (its lazy fixture loader), so the operations are driven through its
Hypothesis strategies directly.
"""

from __future__ import annotations

import os

import pytest
import schemathesis
from hypothesis import HealthCheck, given, settings

from schemathesis.transport.asgi import ASGI_TRANSPORT
from schemathesis.transport.requests import binary_serializer

from .helpers import upload_body

# PUT /api/throws/{id}/video takes the clip's raw bytes as video/webm or video/mp4 (issue 21):
# send generated bodies as bytes, as for application/octet-stream.
ASGI_TRANSPORT.serializer("video/webm", "video/mp4")(binary_serializer)

EXAMPLES = int(os.environ.get("MOLADIS_SCHEMATHESIS_EXAMPLES", "15"))


@pytest.fixture
def callers(client, world, simulated):  # noqa: ANN001, ANN201
    coach = world.user("coach")
    login = world.user("athlete", created_by=coach)
    squad = world.squad(coach)
    athlete = world.athlete(squad, "Ana", login=login)
    world.athlete(squad, "Bea")
    res = client.post("/api/throws", json=upload_body(athlete.id, simulated[1]), headers=coach.headers)
    assert res.status_code == 201, res.text
    client.post("/api/sessions", json={"squad_id": squad.id, "date": "2026-05-01"}, headers=coach.headers)
    return {"athlete": login.headers, "coach": coach.headers}


def test_no_operation_answers_a_server_error(app, callers):  # noqa: ANN001
    schema = schemathesis.openapi.from_asgi("/api/openapi.json", app)
    operations = [result.ok() for result in schema.get_all_operations()]
    errors: list[str] = []
    sent = 0
    ok = {"athlete": 0, "coach": 0}

    for operation in operations:
        @given(case=operation.as_strategy())
        @settings(max_examples=EXAMPLES, deadline=None, derandomize=True, database=None,
                  suppress_health_check=list(HealthCheck))
        def run(case) -> None:  # noqa: ANN001
            nonlocal sent
            # The athlete first: the coach may delete what the athlete may only read.
            for role, headers in callers.items():
                response = case.call(headers=headers)
                sent += 1
                ok[role] += response.status_code < 300
                if response.status_code >= 500:
                    errors.append(f"{role} {case.method} {case.formatted_path} -> {response.status_code}: "
                                  f"{response.text[:200]} (query {case.query}, body {str(case.body)[:200]})")

        run()
    print(f"schemathesis: {len(operations)} operations, {sent} requests, {ok} answered 2xx, "
          f"{len(errors)} server errors")
    assert len(operations) >= 30
    assert ok["athlete"] > 0 and ok["coach"] > 0  # the tokens work: not everything was a 401
    assert errors == [], "\n".join(errors[:20])

"""The audit's crossing count (issue 24, "Done when"): another coach, an athlete of another
squad and an anonymous client try every API route that names a row of coach A's, with A's ids;
none may read or change it. The count goes into the run's audit line (conftest.py)."""

from __future__ import annotations

import re

from .conftest import audit_tally
from .helpers import upload_body

SAFE_ANSWERS = {401, 403, 404, 405, 409, 422}


def test_no_route_crosses_between_tenants(app, client, backend, world, simulated):
    coach_a, coach_b = world.user("coach"), world.user("coach")
    squad_a, squad_b = world.squad(coach_a, "A"), world.squad(coach_b, "B")
    ana = world.athlete(squad_a, "Ana")
    cy_login = world.user("athlete")
    world.athlete(squad_b, "Cy", login=cy_login)
    throw = client.post("/api/throws", json=upload_body(ana.id, simulated[1]), headers=coach_a.headers).json()
    session = client.post("/api/sessions", json={"squad_id": squad_a.id, "date": "2026-12-01"}, headers=coach_a.headers)
    assert session.status_code == 201, session.text
    device_id = throw["device_id"]
    ids = {"squad_id": squad_a.id, "athlete_id": ana.id, "throw_id": throw["id"], "session_id": session.json()["id"],
           "device_id": device_id, "user_id": coach_a.id}
    probes, crossings = 0, []
    for template, operations in app.openapi()["paths"].items():  # every documented route
        names = re.findall(r"\{(\w+)\}", template)
        if not names or any(n not in ids for n in names):
            continue
        path = template.format(**ids)
        for method in sorted(m.upper() for m in operations):
            for who, headers in (("coach B", coach_b.headers), ("athlete of B", cy_login.headers), ("anonymous", {})):
                res = client.request(method, path, headers=headers, json={} if method in ("POST", "PATCH") else None)
                probes += 1
                if res.status_code not in SAFE_ANSWERS:
                    crossings.append((who, method, path, res.status_code))
    # A's rows are all still there, unchanged
    assert client.get(f"/api/throws/{throw['id']}", headers=coach_a.headers).status_code == 200
    assert client.get(f"/api/athletes/{ana.id}", headers=coach_a.headers).json()["name"] == "Ana"
    tally = audit_tally(backend.name)
    tally["probes"] += probes
    tally["crossings"] += len(crossings)
    print(f"\n[issue 24 audit, {backend.name}] {probes} cross-tenant probes, {len(crossings)} crossings")
    assert probes > 60, probes
    assert crossings == [], crossings

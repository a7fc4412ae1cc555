"""PostgreSQL plans every statement for the values it runs with (core/db.py, PG_PLAN_OPTIONS):
psycopg prepares a statement on its 5th run and PostgreSQL would then reuse one generic plan for
every athlete, 2.33 ms instead of 0.92 for a trend's latest throws at 10,000 throws per athlete
(bench/server-profile.md, round 13)."""

from __future__ import annotations

import pytest
from sqlalchemy import text

from moladis.app.core.config import Settings
from moladis.app.core.db import make_engine, settings_timeouts

from .helpers import SECRET


@pytest.mark.parametrize("with_timeouts", [False, True], ids=["cli", "server"])
def test_every_pooled_connection_plans_for_its_values(postgres_cluster, with_timeouts):
    timeouts = settings_timeouts(Settings(database_url=postgres_cluster.url, secret_key=SECRET)) if with_timeouts else None
    engine = make_engine(postgres_cluster.url, timeouts=timeouts)
    try:
        for _ in range(2):  # a fresh connection, then one back from the pool
            with engine.connect() as conn:
                assert conn.execute(text("SHOW plan_cache_mode")).scalar() == "force_custom_plan"
                if with_timeouts:  # the server's timeouts are still set beside it
                    assert conn.execute(text("SHOW lock_timeout")).scalar() != "0"
    finally:
        engine.dispose()

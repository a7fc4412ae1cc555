"""The PostgreSQL the tests start: missing binaries are a clear failure, never a skip."""

from __future__ import annotations

import pytest

from moladis.app import pgcluster


def test_missing_postgresql_binaries_fail_with_an_install_hint(monkeypatch):
    monkeypatch.setattr(pgcluster.glob, "glob", lambda _pattern: [])
    with pytest.raises(pgcluster.PostgresUnavailable, match="apt-get install postgresql"):
        pgcluster.find_bindir()


def test_the_session_cluster_is_real_postgresql_on_a_unix_socket(postgres_cluster):
    import psycopg

    with psycopg.connect(host=str(postgres_cluster.socket_dir), port=postgres_cluster.port,
                         user="postgres", dbname=postgres_cluster.dbname) as conn:
        version = conn.execute("SHOW server_version").fetchone()[0]
        listen = conn.execute("SHOW listen_addresses").fetchone()[0]
    assert version.split(".")[0] == pgcluster.find_bindir().parent.name  # e.g. 15
    assert listen == ""  # no TCP port opened by the tests

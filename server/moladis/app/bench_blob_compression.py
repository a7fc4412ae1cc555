"""PostgreSQL's cost of compressing an upload's blobs: one INSERT into tables like throw_data
with pglz (the default), lz4 and no compression (STORAGE EXTERNAL).

    cd /tmp && PYTHONPATH=<tree>/server .venv/bin/python -m moladis.app.bench_blob_compression

The blobs are the bench's simulated capture logs, two thirds of one (the raw samples' size
class) and a float32 (2,856, 8) path, the shapes throw_data holds; the wall time of each INSERT
is the server's work (the client sends the bytes and waits). Prints the p50 and the table's
size per row (issue 25 round 9, migration 0014_fixed_cost). Round 11: "lz4, no raw samples" is
lz4 with the raw-samples blob left NULL (they can be decoded again from the log): what storing
them costs the INSERT."""
import time, statistics, uuid
import psycopg
from moladis.app import bench, pgcluster
from moladis.app.crud.throws import decode_and_process
logs = bench.simulated_logs(6)
import numpy as np
cluster = pgcluster.start_cluster()
try:
    dsn = f"host={cluster.socket_dir} port={cluster.port} user=postgres dbname={cluster.dbname}"
    with psycopg.connect(dsn, autocommit=True) as c:  # noqa: SIM117
        print(c.execute("show server_version").fetchone(), c.execute("select setting from pg_settings where name='default_toast_compression'").fetchone())
        blobs = []
        for log in logs:
            decode_and_process(log)  # a capture the upload path accepts
            blobs.append(log)
        print("log bytes", [len(b) for b in blobs][:3])
        variants = (("pglz", ""), ("lz4", "COMPRESSION lz4"), ("external", None), ("lz4_no_raw", "COMPRESSION lz4"))
        for name, ddl in variants:
            c.execute(f"DROP TABLE IF EXISTS t_{name}")
            c.execute(f"CREATE TABLE t_{name} (id uuid primary key, a bytea {ddl or ''}, b bytea {ddl or ''}, c bytea {ddl or ''})")
            if ddl is None:
                for col in "abc": c.execute(f"ALTER TABLE t_{name} ALTER COLUMN {col} SET STORAGE EXTERNAL")
        rng = np.random.default_rng(1)
        res = {k: [] for k, _ in variants}
        for rnd in range(8):
            for name in res:
                for log in blobs:
                    # raw samples and trajectory stand-ins of the real sizes: the log's bytes and float32 noise-free path
                    traj = np.cumsum(rng.normal(size=(2856, 8)).astype(np.float32), axis=0).astype(np.float32).tobytes()
                    t0 = time.perf_counter()
                    raw = None if name == "lz4_no_raw" else log[: len(log) * 2 // 3]
                    c.execute(f"INSERT INTO t_{name} VALUES (%s, %s, %s, %s)", (uuid.uuid4(), log, raw, traj))
                    res[name].append((time.perf_counter() - t0) * 1000)
        for name, v in res.items():
            size = c.execute(f"select pg_total_relation_size('t_{name}')").fetchone()[0]
            print(f"{name:10s} INSERT wall p50 {statistics.median(v):.2f} ms  mean {statistics.mean(v):.2f}  table {size/len(v)/1024:.0f} kB/row")
finally:
    cluster.stop()

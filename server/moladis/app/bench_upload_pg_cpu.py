"""Where a PostgreSQL upload's wall time goes that our CPU does not show: the server's own CPU.

    cd /tmp && PYTHONPATH=<tree>/server .venv/bin/python -m moladis.app.bench_upload_pg_cpu 15 <label>

Uploads through bench.InProcessClient on a fresh PostgreSQL cluster (bench.populate, 20 throws
per athlete): per upload, the wall time, this process's CPU, and the CPU of the PostgreSQL
server's processes (utime + stime of the postmaster's children from /proc, which includes any
autovacuum worker). Run it for two trees one after the other (issue 25 round 9: pglz against
lz4 blobs, migration 0014_fixed_cost). /proc's clock ticks are 10 ms: over 15 uploads each
figure is good to about 1 ms."""
import base64, os, sys, time, uuid
from pathlib import Path
from moladis.app import bench, pgcluster
from moladis.app.core.config import Settings
from moladis.app.core.db import make_engine, make_sessionmaker, run_migrations
from moladis.app.crud.logins import issue_token
from moladis.app.main import create_app
from moladis.app.models import User
n, tag = int(sys.argv[1]) if len(sys.argv) > 1 else 15, sys.argv[2] if len(sys.argv) > 2 else ""
TICK = os.sysconf("SC_CLK_TCK")
def pg_cpu_s(cluster):
    master = int((cluster.data_dir / "postmaster.pid").read_text().split()[0])
    total = 0
    for pid in os.listdir("/proc"):
        if not pid.isdigit(): continue
        try:
            st = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        except OSError: continue
        if int(st[1]) == master or int(pid) == master:
            total += int(st[11]) + int(st[12])
    return total / TICK
logs = bench.simulated_logs(n + 3)
cluster = pgcluster.start_cluster()
try:
    url = cluster.url
    run_migrations(url)
    coach_id, squad_ids, athlete_ids, _ = bench.populate(url, 20)
    app = create_app(Settings(database_url=url, secret_key=bench.SECRET, web_dist=Path("/nonexistent")), serve_web=False)
    e = make_engine(url)
    with make_sessionmaker(e)() as db:
        token = issue_token(db, user=db.get(User, coach_id), secret_key=bench.SECRET, expire_minutes=60)
    e.dispose()
    h = {"Authorization": "Bearer " + token}
    bodies = [dict(id=str(uuid.uuid4()), athlete_id=int(athlete_ids[0]), implement_kg=2.0,
                   capture_log_b64=base64.b64encode(log).decode()) for log in logs]
    with bench.InProcessClient(app) as client:
        for b in bodies[:3]: assert client.request("POST", "/api/throws", headers=h, json=b).status_code == 201
        time.sleep(0.5)
        s0, c0, t0 = pg_cpu_s(cluster), time.process_time(), time.perf_counter()
        for b in bodies[3:]: assert client.request("POST", "/api/throws", headers=h, json=b).status_code == 201
        s1, c1, t1 = pg_cpu_s(cluster), time.process_time(), time.perf_counter()
    print(f"{tag:10s} per upload: wall {1000*(t1-t0)/n:.1f} ms, our CPU {1000*(c1-c0)/n:.1f} ms, PostgreSQL server CPU {1000*(s1-s0)/n:.1f} ms", flush=True)
finally:
    cluster.stop()

"""A throwaway PostgreSQL cluster from Debian's packages, for the tests and the benchmark.

initdb into a temp dir, pg_ctl start on a free port with the unix socket in that dir (no TCP),
createdb, and stop + remove on teardown. As root, the server binaries run as the `postgres` system
user (PostgreSQL refuses to run as root). Missing binaries are a test failure, not a skip.
"""

from __future__ import annotations

import glob
import os
import pwd
import shutil
import socket
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path


class PostgresUnavailable(RuntimeError):
    pass


def find_bindir() -> Path:
    candidates = sorted(glob.glob("/usr/lib/postgresql/*/bin/initdb"), reverse=True)
    if not candidates:
        raise PostgresUnavailable(
            "PostgreSQL server binaries not found: expected /usr/lib/postgresql/<version>/bin/initdb "
            "(install Debian's 'postgresql' package: apt-get install postgresql, or make system-packages)"
        )
    return Path(candidates[0]).parent


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@dataclass
class PostgresCluster:
    bindir: Path
    root: Path
    port: int
    dbname: str = "moladis_test"

    @property
    def data_dir(self) -> Path:
        return self.root / "data"

    @property
    def socket_dir(self) -> Path:
        return self.root / "sock"

    @property
    def url(self) -> str:
        return f"postgresql+psycopg://postgres@/{self.dbname}?host={self.socket_dir}&port={self.port}"

    def _run(self, *args: str) -> None:
        cmd = list(args)
        if os.geteuid() == 0:
            cmd = ["runuser", "-u", "postgres", "--", *cmd]
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
        if proc.returncode != 0:
            raise PostgresUnavailable(f"{' '.join(args[:2])} failed ({proc.returncode}): {proc.stderr.strip()[-2000:]}")

    def start(self) -> None:
        self.socket_dir.mkdir(parents=True)
        if os.geteuid() == 0:
            try:
                pw = pwd.getpwnam("postgres")
            except KeyError:
                raise PostgresUnavailable("running as root but there is no 'postgres' system user "
                                          "(it comes with Debian's postgresql package)") from None
            for path in (self.root, self.socket_dir):
                os.chown(path, pw.pw_uid, pw.pw_gid)
        b = self.bindir
        self._run(str(b / "initdb"), "-D", str(self.data_dir), "-U", "postgres", "--auth=trust",
                  "-E", "UTF8", "--locale=C", "--no-sync")
        # Durability off: a test cluster trades crash safety for speed.
        opts = (f"-p {self.port} -k {self.socket_dir} -c listen_addresses='' -c fsync=off "
                f"-c synchronous_commit=off -c full_page_writes=off -c max_connections=200")
        self._run(str(b / "pg_ctl"), "-D", str(self.data_dir), "-o", opts, "-l", str(self.root / "log"),
                  "-w", "-t", "60", "start")
        self._run(str(b / "createdb"), "-h", str(self.socket_dir), "-p", str(self.port), "-U", "postgres",
                  self.dbname)

    def stop(self) -> None:
        try:
            self._run(str(self.bindir / "pg_ctl"), "-D", str(self.data_dir), "-m", "immediate", "-w", "stop")
        finally:
            shutil.rmtree(self.root, ignore_errors=True)


def start_cluster() -> PostgresCluster:
    bindir = find_bindir()
    root = Path(tempfile.mkdtemp(prefix="moladis-pg-"))
    os.chmod(root, 0o755)
    cluster = PostgresCluster(bindir=bindir, root=root, port=free_port())
    try:
        cluster.start()
    except BaseException:
        shutil.rmtree(root, ignore_errors=True)
        raise
    return cluster

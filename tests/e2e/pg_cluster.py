"""A throwaway PostgreSQL cluster for the browser tests, reusing the server tests' helper
(server/tests/app/pg.py). Prints {"url": ...} on one line, keeps the cluster until stdin closes
(so it goes away even if the runner dies), then stops and removes it."""

from __future__ import annotations

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "server" / "tests" / "app"))

from pg import start_cluster  # noqa: E402


def main() -> int:
    cluster = start_cluster()
    try:
        print(json.dumps({"url": cluster.url}), flush=True)
        sys.stdin.read()
    finally:
        cluster.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())

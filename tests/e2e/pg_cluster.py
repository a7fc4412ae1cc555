"""A throwaway PostgreSQL cluster for the browser tests, reusing the server's helper
(moladis.app.pgcluster, shared with the server tests and bench). Prints {"url": ...} on one line, keeps the cluster until stdin closes
(so it goes away even if the runner dies), then stops and removes it."""

from __future__ import annotations

import json
import sys

from moladis.app.pgcluster import start_cluster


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

"""Print the OpenAPI document (for the web's typed client):
`.venv/bin/python -m moladis.app.openapi > web/src/api/openapi.json`."""

from __future__ import annotations

import json
import sys

from moladis.app.core.config import Settings
from moladis.app.main import create_app


def openapi_document() -> dict:
    # A throwaway in-memory settings object: the schema does not depend on the database.
    settings = Settings(database_url="sqlite://", secret_key="openapi-export-only-this-is-not-a-secret")
    return create_app(settings, serve_web=False).openapi()


def main() -> int:
    json.dump(openapi_document(), sys.stdout, sort_keys=True, indent=2)
    sys.stdout.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The REST API's OpenAPI document, as the app builds it, for ``shared/openapi.json``.

``python -m babbler.server.openapi > shared/openapi.json`` writes it; a backend test fails
when the stored copy is stale, and the page's test (``frontend/src/api/openapi.test.ts``)
checks the fields its REST parsers read against it, as ``shared/protocol.schema.json`` is
checked for the WebSocket messages.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any


def document() -> dict[str, Any]:
    """The OpenAPI document of :func:`babbler.server.app.create_app` (no database is opened)."""
    from babbler.server.app import create_app
    from babbler.server.settings import Settings

    return create_app(Settings(frontend_dist=Path("/nonexistent"))).openapi()


if __name__ == "__main__":
    json.dump(document(), sys.stdout, indent=2, sort_keys=True)
    sys.stdout.write("\n")

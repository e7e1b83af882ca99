"""The built page's hashed bundles (``frontend/dist/assets``): compressed and cached for good.

Vite names every bundle by a hash of its content (``index-BTur0Y_9.js``), so a name never
changes meaning: each answer may be cached for a year (``immutable``). The build writes a
gzip twin of each script and style sheet (``index-….js.gz``, frontend/vite.config.ts); a
client that accepts gzip gets the twin's bytes with ``Content-Encoding: gzip``, everyone
else the file itself. Nothing is compressed per request.
"""

from __future__ import annotations

import mimetypes
import stat

from starlette.datastructures import Headers
from starlette.responses import FileResponse, Response
from starlette.staticfiles import StaticFiles
from starlette.types import Scope

__all__ = ["IMMUTABLE", "HashedAssets"]

IMMUTABLE = "public, max-age=31536000, immutable"


def _accepts_gzip(scope: Scope) -> bool:
    accepted = Headers(scope=scope).get("accept-encoding", "")
    return any(part.split(";")[0].strip() == "gzip" for part in accepted.split(","))


class HashedAssets(StaticFiles):
    """:class:`StaticFiles` for content-hashed files: long-lived caching, precompressed gzip twins."""

    async def get_response(self, path: str, scope: Scope) -> Response:
        if _accepts_gzip(scope) and not path.endswith(".gz"):
            full_path, found = self.lookup_path(path + ".gz")
            if found is not None and stat.S_ISREG(found.st_mode):
                media_type = mimetypes.guess_type(path)[0] or "application/octet-stream"
                return FileResponse(full_path, stat_result=found, media_type=media_type,
                                    headers={"Content-Encoding": "gzip", "Vary": "Accept-Encoding",
                                             "Cache-Control": IMMUTABLE})
        response = await super().get_response(path, scope)
        if response.status_code == 200:
            response.headers["Cache-Control"] = IMMUTABLE
            response.headers["Vary"] = "Accept-Encoding"
        return response

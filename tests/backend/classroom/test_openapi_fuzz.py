"""Schemathesis against the OpenAPI spec (``/openapi.json``), on the ASGI app: no route answers 500,
and the answers follow the spec, whatever the generated paths, queries, headers and bodies
(bounded examples per operation).

Two servers: one on loopback (no token needed: the routes' own checks are reached) and a classroom
one (tokens required: the access checks are reached). Checks left out, and why:

- ``allow_header_conformance``: a 405's ``Allow`` lists the methods of one Starlette route, while
  FastAPI makes one route per method on a path (a framework quirk, not an API promise);
- ``positive_data_acceptance``: a request can fit the schema and still be refused on purpose
  (a brain file is a "binary string" to the schema, but random bytes are no brain; a name of
  blanks has a length of 1);
- on loopback, ``ignored_auth``: there, no token is needed by design (see babbler.server.access).
"""

from __future__ import annotations

import atexit
import shutil
import tempfile
from pathlib import Path

import schemathesis
from hypothesis import HealthCheck, settings
from schemathesis import checks

from babbler.server.app import create_app
from babbler.server.settings import Settings

_FOLDER = Path(tempfile.mkdtemp(prefix="babbler-schemathesis-"))
atexit.register(shutil.rmtree, _FOLDER, ignore_errors=True)
EXCLUDED = [checks.allow_header_conformance, checks.positive_data_acceptance]


def _app(name: str, **overrides: object):
    return create_app(Settings(db_path=_FOLDER / f"{name}.sqlite3", frontend_dist=_FOLDER / "no-page",
                               tick_seconds=0.1, max_robots=40, max_brain_file_bytes=1024 * 1024,
                               public_names=("testserver", "localhost"), **overrides))


home = schemathesis.openapi.from_asgi("/openapi.json", _app("home"))
classroom = schemathesis.openapi.from_asgi("/openapi.json", _app("classroom", require_tokens=True,
                                                                 host_token="schemathesis-host-token-0123"))
FUZZ = settings(max_examples=25, deadline=None, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much, HealthCheck.data_too_large])


@home.parametrize()
@FUZZ
def test_every_route_on_loopback(case) -> None:
    case.call_and_validate(excluded_checks=[*EXCLUDED, checks.ignored_auth])


@classroom.parametrize()
@FUZZ
def test_every_route_in_a_classroom(case) -> None:
    case.call_and_validate(excluded_checks=EXCLUDED)

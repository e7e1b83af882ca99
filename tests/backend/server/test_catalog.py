"""``GET /api/catalog`` serves each list of names from its registry; ``shared/openapi.json`` is not stale."""

from __future__ import annotations

import json

from fastapi.testclient import TestClient

from babbler import learners
from babbler.mouth.voices import VOICE_NAMES
from babbler.mouth.vowels import VOWEL_KEYS, get_vowel
from babbler.paths import SHARED_DIR
from babbler.server.app import create_app
from babbler.server.openapi import document
from babbler.server.protocol import TEACHER_MODES, TeacherMessage

from server_testkit import make_settings


def test_the_catalog_is_the_registries(tmp_path) -> None:
    settings = make_settings(tmp_path, max_robots=7)
    with TestClient(create_app(settings)) as client:
        answer = client.get("/api/catalog")
        access = client.get("/api/access").json()
    assert answer.status_code == 200
    catalog = answer.json()
    assert catalog["learners"] == list(learners.names()) and catalog["learners"][0] == "default"
    assert catalog["teachers"] == list(TEACHER_MODES) == ["human", "stage2", "listening"]
    assert catalog["voices"] == list(VOICE_NAMES)
    assert [v["key"] for v in catalog["vowels"]] == list(VOWEL_KEYS)
    assert catalog["vowels"][0] == {"key": "a", "ipa": get_vowel("a").ipa, "keyword": "car", "core": True}
    assert catalog["limits"] == access["limits"] and catalog["limits"]["max_robots"] == 7


def test_the_protocol_accepts_exactly_the_catalog_teachers() -> None:
    schema = TeacherMessage.model_json_schema()["properties"]["mode"]
    assert schema["enum"] == list(TEACHER_MODES)


def test_shared_openapi_document_equals_the_app() -> None:
    stored = json.loads((SHARED_DIR / "openapi.json").read_text())
    assert stored == json.loads(json.dumps(document())), (
        "shared/openapi.json is stale: run `python -m babbler.server.openapi > shared/openapi.json`")

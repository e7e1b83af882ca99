"""The server's settings (pydantic-settings): each variable's reading, its bad values refused with a
message naming the variable, the arguments of ``babbler serve`` winning, and the reference page
listing every setting."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from babbler.errors import InvalidInput
from babbler.server.settings import Settings, SettingsError

REFERENCE = Path(__file__).resolve().parents[3] / "docs" / "reference" / "settings.md"


@pytest.mark.parametrize("variable, text, says", [
    ("BABBLER_MAX_ROBOTS", "0", "max_robots must be an integer >= 1, got 0"),
    ("BABBLER_PORT", "eighty", "valid integer"),
    ("BABBLER_MAX_MESSAGE_BYTES", "100", ">= 1024"),
    ("BABBLER_TICK_SECONDS", "9", "tick_seconds must be in [0.1, 5]"),
    ("BABBLER_TURN_TIMEOUT", "nan", "finite"),
    ("BABBLER_HELLO_TIMEOUT", "0", "hello_timeout must be > 0"),
    ("BABBLER_VOICE_RMS", "1", "voice_rms must be in (0, 1)"),
    ("BABBLER_PACING", "jazz", "choose one of continuous, turn-taking"),
    ("BABBLER_TEACHER", "robot", "unknown teacher 'robot'"),
    ("BABBLER_DURABILITY", "sometimes", "unknown durability"),
    ("BABBLER_OPEN_CREATION", "perhaps", "must be true, false or auto"),
    ("BABBLER_PUBLIC_NAMES", "babbler.example, http://x.example", "without scheme or port"),
    ("BABBLER_DATABASE_URL", "babbler.sqlite3", "must be a URL"),
    ("BABBLER_COMPUTE_SLOTS", "-1", "compute_slots must be an integer >= 0"),
])
def test_a_bad_variable_is_refused_naming_it(monkeypatch: pytest.MonkeyPatch, variable: str, text: str,
                                             says: str) -> None:
    monkeypatch.setenv(variable, text)
    with pytest.raises(SettingsError) as raised:
        Settings.from_env()
    assert str(raised.value).startswith(f"{variable}: ") and says in str(raised.value)
    assert isinstance(raised.value, InvalidInput) and isinstance(raised.value, ValueError)


def test_a_bad_host_token_is_refused_without_showing_it(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("BABBLER_HOST_TOKEN", "a secret of spaces")
    with pytest.raises(SettingsError, match="BABBLER_HOST_TOKEN") as raised:
        Settings.from_env()
    assert "secret" not in str(raised.value)


def test_every_problem_is_named_at_once() -> None:
    with pytest.raises(SettingsError) as raised:
        Settings(max_robots=0, pacing="jazz", max_connections=True)
    assert {part.split(":")[0] for part in str(raised.value).split("; ")} == {
        "BABBLER_MAX_ROBOTS", "BABBLER_PACING", "BABBLER_MAX_CONNECTIONS"}


def test_the_variables_are_read_as_text(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv("BABBLER_DB", str(tmp_path / "a.sqlite3"))
    monkeypatch.setenv("BABBLER_DB_PATH", str(tmp_path / "not-this.sqlite3"))  # not a variable of the server
    monkeypatch.setenv("BABBLER_PUBLIC_NAMES", " Babbler.School.Example. ,, 10.0.0.7")
    monkeypatch.setenv("BABBLER_REQUIRE_TOKENS", "")
    monkeypatch.setenv("BABBLER_OPEN_CREATION", "off")
    monkeypatch.setenv("BABBLER_HOST_TOKEN", "  ")
    monkeypatch.setenv("BABBLER_PROFILE_TO", "")
    monkeypatch.setenv("BABBLER_RECONNECT_GRACE", "0")
    settings = Settings.from_env()
    assert settings.db_path == tmp_path / "a.sqlite3" and settings.store_url == f"sqlite:///{tmp_path / 'a.sqlite3'}"
    assert settings.public_names == ("babbler.school.example", "10.0.0.7")
    assert settings.require_tokens is None and settings.open_creation is False
    assert settings.host_token is None and settings.profile_to is None and settings.reconnect_grace == 0.0


def test_the_arguments_of_serve_win_over_the_variables(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv("BABBLER_HOST", "0.0.0.0")
    monkeypatch.setenv("BABBLER_PORT", "8100")
    monkeypatch.setenv("BABBLER_DB", str(tmp_path / "env.sqlite3"))
    # babbler serve passes its options, None when not given
    settings = Settings.from_env(host=None, port=9001, db_path=tmp_path / "argument.sqlite3")
    assert (settings.host, settings.port, settings.db_path) == ("0.0.0.0", 9001, tmp_path / "argument.sqlite3")
    assert settings.tokens_required and not settings.creation_open
    with pytest.raises(SettingsError, match="BABBLER_PORT"):
        Settings.from_env(port=True)


def test_settings_are_frozen_and_keep_their_secrets_out_of_repr() -> None:
    settings = Settings(host_token="x" * 20, database_url="postgresql://user:password@db/babbler")
    assert "password" not in repr(settings) and "x" * 20 not in repr(settings)
    with pytest.raises(Exception):
        settings.port = 1  # type: ignore[misc]


def test_the_reference_page_describes_every_setting() -> None:
    page = REFERENCE.read_text(encoding="utf-8")
    described = set(re.findall(r"^    (\w+):", page, re.M))
    assert set(Settings.model_fields) <= described

"""Brain files: one robot's brain and metadata as a single safe file (JSON + arrays, no pickle).

A brain file is a :mod:`babbler.serialization` file of kind ``"brain"`` whose tree is::

    {
        "robot": {"name": str, "learner": str, "voice": str, "config": {...JSON...},
                  "ticks": int, "contexts": int},
        "tick": int,           # the tick counter the brain was saved at
        "brain": {...},        # the brain state tree
    }

Checkpoints in the database are files of the same kind and version holding the brain
state tree alone (:func:`encode_brain` / :func:`decode_brain`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from babbler import serialization, validation
from babbler.errors import InvalidInput, WrongType
from babbler.store.errors import BrainFileError
from babbler.store.records import Robot, check_count, encode_json

BRAIN_FILE_KIND = "brain"
BRAIN_FILE_VERSION = 1
MAX_TEXT_CHARS = 200

_ROBOT_KEYS = ("name", "learner", "voice", "config", "ticks", "contexts")
_TOP_KEYS = ("robot", "tick", "brain")


@dataclass(frozen=True)
class BrainFile:
    """The content of a brain file, checked (see the module docstring for the fields)."""

    name: str
    learner: str
    voice: str
    config: dict[str, Any]
    ticks: int
    contexts: int
    tick: int
    brain_tree: dict[str, Any]


def encode_brain(brain_tree: dict[str, Any]) -> bytes:
    """A brain state tree as the bytes of a safe file (raises TypeError/ValueError for non-plain values)."""
    if not isinstance(brain_tree, dict):
        raise WrongType(f"a brain tree must be a dict, got {type(brain_tree).__name__}")
    return serialization.dumps(brain_tree, kind=BRAIN_FILE_KIND, version=BRAIN_FILE_VERSION)


def decode_brain(data: bytes, limits: serialization.Limits = serialization.DEFAULT_LIMITS) -> dict[str, Any]:
    """The brain state tree of :func:`encode_brain` bytes (raises :class:`~babbler.serialization.UnsafeFileError`)."""
    tree, _ = serialization.loads(data, kind=BRAIN_FILE_KIND, versions=[BRAIN_FILE_VERSION], limits=limits)
    if not isinstance(tree, dict):
        raise serialization.UnsafeFileError("a brain must be a mapping")
    return tree


def brain_file_tree(robot: Robot, tick: int, brain_tree: dict[str, Any]) -> dict[str, Any]:
    """The tree of the brain file of ``robot`` whose brain ``brain_tree`` was saved at tick ``tick``."""
    return {
        "robot": {
            "name": robot.name,
            "learner": robot.learner,
            "voice": robot.voice,
            "config": robot.config,
            "ticks": robot.ticks,
            "contexts": robot.contexts,
        },
        "tick": tick,
        "brain": brain_tree,
    }


def read_brain_file(
    source: str | Path | bytes, limits: serialization.Limits = serialization.DEFAULT_LIMITS
) -> BrainFile:
    """Read and check a brain file (a path or its bytes), treating it as hostile.

    Checks the archive (sizes within ``limits``, members, format, kind, version) and the
    top level of the tree (required keys and nothing else, types, ranges). The brain part
    itself is only checked to be a mapping; deep checks belong to the brain.

    Raises:
        BrainFileError: naming the first problem found.
    """
    try:
        if isinstance(source, (bytes, bytearray, memoryview)):
            tree, _ = serialization.loads(
                bytes(source), kind=BRAIN_FILE_KIND, versions=[BRAIN_FILE_VERSION], limits=limits
            )
        else:
            tree, _ = serialization.load(source, kind=BRAIN_FILE_KIND, versions=[BRAIN_FILE_VERSION], limits=limits)
    except serialization.UnsafeFileError as error:
        raise BrainFileError(f"not a valid brain file: {error}") from None
    try:
        return _check_tree(tree)
    except (TypeError, ValueError) as error:
        raise BrainFileError(f"not a valid brain file: {error}") from None


def _check_tree(tree: Any) -> BrainFile:
    _check_keys(tree, _TOP_KEYS, "the file")
    robot = tree["robot"]
    _check_keys(robot, _ROBOT_KEYS, "'robot'")
    for key in ("name", "learner", "voice"):
        check_name(robot[key], f"robot.{key}")
    if not isinstance(robot["config"], dict):
        raise WrongType(f"robot.config must be a mapping, got {type(robot['config']).__name__}")
    encode_json(robot["config"], "robot.config")
    check_count(robot["ticks"], "robot.ticks")
    check_count(robot["contexts"], "robot.contexts")
    check_count(tree["tick"], "tick")
    if not isinstance(tree["brain"], dict):
        raise WrongType(f"brain must be a mapping, got {type(tree['brain']).__name__}")
    return BrainFile(
        name=robot["name"],
        learner=robot["learner"],
        voice=robot["voice"],
        config=robot["config"],
        ticks=robot["ticks"],
        contexts=robot["contexts"],
        tick=tree["tick"],
        brain_tree=tree["brain"],
    )


def check_name(value: Any, name: str) -> None:
    """A non-empty string of at most :data:`MAX_TEXT_CHARS` characters, each shown as written
    (:func:`babbler.validation.name_text`)."""
    validation.name_text(value, name, MAX_TEXT_CHARS)


def _check_keys(value: Any, keys: tuple[str, ...], where: str) -> None:
    if not isinstance(value, dict):
        raise WrongType(f"{where} must be a mapping, got {type(value).__name__}")
    missing = [key for key in keys if key not in value]
    if missing:
        raise InvalidInput(f"{where} lacks the key(s) {missing}")
    extra = sorted(set(value) - set(keys))
    if extra:
        raise InvalidInput(f"{where} has unexpected key(s) {extra}")

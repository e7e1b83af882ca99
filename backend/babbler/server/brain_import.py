"""The deep checks of an imported brain file: only a brain that can tick is stored.

:func:`check_importable` runs after :func:`~babbler.store.brain_file.read_brain_file` has
checked the archive and the file's top level, and refuses, naming the first problem:

- a value that no live brain holds: a non-finite float or one beyond :data:`MAX_MAGNITUDE`
  (in any array or field), an integer beyond :data:`MAX_COUNT` (a counter or an id that the
  next tick would carry past what the database stores); a numpy generator's state words, which
  are 128-bit, are the one exception;
- a ``robot.config`` that is not a brain configuration, is longer than
  :data:`MAX_CONFIG_BYTES` as JSON, or differs from the brain's own;
- a brain that does not rebuild (:func:`babbler.brain.validate_brain_tree`), or whose rebuilt
  copy cannot tick once on silence, give each context's best action, and propose and take "no
  reward" for its first :data:`TRIAL_PROPOSALS` contexts, with actions of 10 finite values (a
  learner whose arrays do not match the configuration fails one of them). A proposal costs up to some 20 ms: the trial stays well
  under a second.

The trial runs on a copy that is thrown away; what is stored is the file's tree.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np

from babbler import serialization, validation
from babbler.brain import validate_brain_tree
from babbler.brain.babbling import robot_learner
from babbler.errors import InvalidInput
from babbler.learners import resolve_saved
from babbler.server.settings import Settings
from babbler.store import BrainFileError
from babbler.store.brain_file import BrainFile

__all__ = ["MAX_CONFIG_BYTES", "MAX_COUNT", "MAX_MAGNITUDE", "TRIAL_PROPOSALS", "check_importable", "import_limits"]

MAX_COUNT = 2**53  # a tick a millisecond would take 285,000 years to get there
MAX_MAGNITUDE = 1e12  # the largest float a trained brain holds is near 2e5 (its clock times, its statistics)
MAX_CONFIG_BYTES = 4096
_GENERATOR_KEY = "bit_generator"  # numpy's Generator state: {"bit_generator": "PCG64", "state": {...}}
_ACTION_DIM = 10
TRIAL_PROPOSALS = 32


MAX_MANIFEST_BYTES = 16 * 1024 * 1024  # a trained brain's manifest: ~40 KB after 1,500 ticks
MAX_MEMBER_BYTES = 64 * 1024 * 1024  # one array; a leaf of 200 prototypes is 1.2 MB
MAX_VALUES = 1_000_000  # manifest values: parsing a million small lists takes ~60 MB
MAX_EXPANSION = 100  # brain files expand about 3 times


def import_limits(settings: Settings) -> serialization.Limits:
    """The bounds of reading an uploaded brain file on this server."""
    total = settings.max_brain_unpacked_bytes
    return serialization.Limits(max_file_bytes=settings.max_brain_file_bytes, max_total_bytes=total,
                                max_manifest_bytes=min(total, MAX_MANIFEST_BYTES),
                                max_member_bytes=min(total, MAX_MEMBER_BYTES), max_values=MAX_VALUES,
                                max_expansion=MAX_EXPANSION)


def check_importable(content: BrainFile) -> dict[str, Any]:
    """Check an imported brain file's content (see the module docstring); returns its configuration.

    Raises:
        BrainFileError: naming the first problem.
    """
    for value, where in ((content.ticks, "robot.ticks"), (content.contexts, "robot.contexts"), (content.tick, "tick")):
        if value > MAX_COUNT:
            raise BrainFileError(f"not a valid brain file: {where} is {value}, over the limit of 2**53")
    _check_values(content.brain_tree, "brain")
    with _invalid_brain():
        validate_brain_tree(content.brain_tree)
    config = _check_config(content.config, content.brain_tree, content.learner, content.voice)
    with _invalid_brain():
        _trial(content.brain_tree["brain"])
    return config


@contextmanager
def _invalid_brain() -> Iterator[None]:
    """Any error but :class:`BrainFileError` becomes one: a hostile tree can trip any check (a lookup,
    an attribute), and each means that the brain is invalid."""
    try:
        yield
    except BrainFileError:
        raise
    except Exception as error:
        reason = str(error) or type(error).__name__
        raise BrainFileError(f"the brain in this file is not valid: {reason}") from error


def _check_values(tree: Any, where: str) -> None:
    stack: list[tuple[Any, str]] = [(tree, where)]
    while stack:
        value, path = stack.pop()
        if isinstance(value, dict):
            if _GENERATOR_KEY in value:
                continue  # validated by numpy when the generator is rebuilt
            stack.extend((item, f"{path}.{key}") for key, item in value.items())
        elif isinstance(value, list):
            stack.extend((item, f"{path}[{index}]") for index, item in enumerate(value))
        elif isinstance(value, np.ndarray):
            _check_array(value, path)
        elif isinstance(value, bool) or value is None or isinstance(value, str):
            continue
        elif isinstance(value, int):
            if abs(value) > MAX_COUNT:
                raise BrainFileError(f"the brain in this file cannot tick: {path} is {value}, over the limit of 2**53")
        elif isinstance(value, float) and not (math.isfinite(value) and abs(value) <= MAX_MAGNITUDE):
            raise BrainFileError(f"the brain in this file cannot tick: {path} is {value}, not a finite number "
                                 f"within ±{MAX_MAGNITUDE:g}")


def _check_array(array: np.ndarray, path: str) -> None:
    if array.size == 0 or array.dtype.kind == "b":
        return
    if array.dtype.kind == "f":
        if not np.all(np.isfinite(array)):
            raise BrainFileError(f"the brain in this file cannot tick: {path} holds NaN or infinite values")
        if float(np.max(np.abs(array))) > MAX_MAGNITUDE:
            raise BrainFileError(f"the brain in this file cannot tick: {path} holds values beyond ±{MAX_MAGNITUDE:g}")
    elif max(abs(int(array.min())), abs(int(array.max()))) > MAX_COUNT:
        raise BrainFileError(f"the brain in this file cannot tick: {path} holds integers beyond 2**53")


def _check_config(config: dict[str, Any], tree: dict[str, Any], content_learner: str,
                  content_voice: str) -> dict[str, Any]:
    from babbler.brain.brain import BrainConfig

    try:
        validation.json_size(config, "robot.config", MAX_CONFIG_BYTES)
    except InvalidInput as error:
        raise BrainFileError(f"not a valid brain file: {error}") from None
    brain = tree.get("brain")
    own = brain.get("config") if isinstance(brain, dict) else None
    try:
        parsed = BrainConfig.from_dict(config)
        if not isinstance(own, dict) or parsed != BrainConfig.from_dict(own):
            raise ValueError("it differs from the brain's own configuration")
        if (parsed.learner, parsed.voice) != (robot_learner(resolve_saved(content_learner)), content_voice):
            raise ValueError(f"its learner and voice are not robot.learner {content_learner!r} and robot.voice "
                             f"{content_voice!r}")
    except (TypeError, ValueError) as error:
        raise BrainFileError(f"not a valid brain file: robot.config is not this brain's configuration: {error}") from None
    return parsed.to_dict()


def _trial(state: dict[str, Any]) -> None:
    """Rebuild the brain, tick it once on silence and ask every context for its actions."""
    from babbler.brain.brain import Brain

    brain = Brain.from_state_dict(state)
    brain.tick(brain.body.silence_features, now=0.0)
    for rank, (context_id, learner) in enumerate(brain.learners.items()):
        if rank < TRIAL_PROPOSALS:
            _check_action(learner.propose() if learner.pending is None else learner.pending, context_id, "next")
            learner.feedback(None)
        _check_action(learner.best(), context_id, "best")


def _check_action(action: Any, context_id: int, what: str) -> None:
    action = np.asarray(action)
    if action.shape != (_ACTION_DIM,) or not np.all(np.isfinite(action)):
        raise BrainFileError(f"the brain in this file cannot tick: context {context_id}'s {what} action is "
                             f"not {_ACTION_DIM} finite values (shape {action.shape})")

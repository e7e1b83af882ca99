"""``check_learner(name)``: every contract check over one learner.

In the spirit of scikit-learn's ``check_estimator`` and Gymnasium's ``check_env``: a learner
registered in :mod:`babbler.learners` is usable by the brain, the benchmarks and any outside
harness once this passes. The checks, in order (:data:`CHECKS`):

1. ``call_order`` — ``feedback`` before ``propose``, two ``propose`` in a row and an unknown
   label raise :class:`~babbler.learners.base.ProtocolError`; every label of ``LABELS`` and
   None (no reward) is accepted; ``steps`` counts the rounds; the learner's ``name`` is the
   registry name it was asked for.
2. ``determinism`` — the same seed gives the same proposals under the same labels, another
   seed other proposals.
3. ``round_trip`` — ``state_dict`` mid-episode, stored and read back with
   :mod:`babbler.serialization`, restored (with the same repair): the restored learner
   proposes and estimates exactly as the original, with a pending proposal too.
4. ``repair`` — under a repair, every proposal and every ``best()`` is inside the box and
   left unchanged by the repair (feasible).
5. ``bad_options`` — a bad ``dim``, a bad ``start``, and bad values of each of its own
   options raise ValueError; an unknown option raises TypeError. The options and their bad
   values come from the constructor's signature (:func:`options_of`, :func:`bad_values`).
6. ``options`` — ``options()`` returns exactly the constructor's keyword options, and a
   learner built from them reports the same options (``restore`` rebuilds it from them).
7. ``abilities`` — an optional ability (:data:`babbler.learners.abilities.ABILITIES`) is
   declared by subclassing its Protocol, has all its members, and works.

Any failure raises :class:`LearnerCheckError` naming the check.
"""

from __future__ import annotations

import copy
import inspect
import math
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

from babbler import learners
from babbler.errors import Internal
from babbler.learners.abilities import ABILITIES, CrossContextQueue
from babbler.learners.base import LABELS, Label, Learner, ProtocolError, constructor_options
from babbler.serialization import dumps, loads

__all__ = ["CHECKS", "LearnerCheckError", "bad_values", "check_learner", "options_of"]

CHECKS = ("call_order", "determinism", "round_trip", "repair", "bad_options", "options", "abilities")
_STEPS = 24  # rounds per scripted episode (enough for every label and for the seeds to diverge)


class LearnerCheckError(Internal, AssertionError):
    """A learner broke the contract; the message names the check."""


def _fail(check: str, message: str) -> None:
    raise LearnerCheckError(f"check_learner: {check}: {message}")


def options_of(cls: type[Learner]) -> dict[str, inspect.Parameter]:
    """The constructor's own keyword options of ``cls`` (every parameter after ``repair``), by name."""
    return constructor_options(cls)


def bad_values(parameter: inspect.Parameter) -> tuple[Any, ...]:
    """Values the option ``parameter`` must refuse with ValueError, from its default and annotation.

    Every option refuses a word that is none of its choices (``"no such value"``); a flag also
    refuses the word ``"yes"``; a number (or ``number | None``) also NaN; a sequence of numbers
    also the same number of NaNs.
    """
    default, annotation = parameter.default, str(parameter.annotation)
    values: list[Any] = ["no such value"]
    if isinstance(default, (bool, np.bool_)):
        values.append("yes")
    elif isinstance(default, (int, float, np.integer, np.floating)) or (
            default is None and ("int" in annotation or "float" in annotation) and "tuple" not in annotation):
        values.append(math.nan)
    elif isinstance(default, (tuple, list)) and all(isinstance(v, (int, float)) for v in default):
        values.append(type(default)(math.nan for _ in default))
    return tuple(values) if default is not inspect.Parameter.empty else ("no such value",)


def _repair(x: np.ndarray) -> np.ndarray:
    """A test repair: the first coordinate may not exceed the second (as formants keep their order)."""
    x = np.array(x, dtype=np.float64)
    if x.size >= 2 and x[0] > x[1]:
        x[0] = x[1] = (x[0] + x[1]) / 2.0
    return x


class _Teacher:
    """A scripted ST-1-like teacher: Good within half the level's distance, Bad when farther, every 5th silent."""

    def __init__(self, target: np.ndarray, start: np.ndarray) -> None:
        self.target = target
        self.level = float(np.linalg.norm(start - target)) / 2.0
        self.previous = float(np.linalg.norm(start - target))
        self.count = 0

    def label(self, x: np.ndarray) -> Label:
        self.count += 1
        distance = float(np.linalg.norm(x - self.target))
        previous, self.previous = self.previous, distance
        if self.count % 5 == 0:
            return None
        if distance <= self.level:
            self.level /= 2.0
            return "good"
        return "bad" if distance > previous else "none"


class _Harness:
    """Builds the learner under test and plays scripted episodes with it."""

    def __init__(self, name: str | None, cls: type[Learner], dim: int, seed: int) -> None:
        self.name, self.cls, self.dim, self.seed = name, cls, dim, seed
        rng = np.random.default_rng(seed)
        self.start = rng.uniform(0.2, 0.8, dim)
        self.target = _repair(rng.uniform(0.0, 1.0, dim))

    def make(self, seed: int | None = None, repair: Callable[[np.ndarray], np.ndarray] | None = None,
             **options: Any) -> Learner:
        return self.cls(dim=self.dim, start=self.start, seed=self.seed if seed is None else seed, repair=repair,
                        **options)

    def restore(self, state: dict[str, Any], repair: Callable[[np.ndarray], np.ndarray] | None) -> Learner:
        if self.name is not None:
            return learners.restore(state, repair=repair)
        learner = self.cls(dim=int(state["dim"]), start=np.asarray(state["start"]), seed=int(state["seed"]),
                           repair=repair, **state.get("options", {}))
        learner.load_state_dict(state)
        return learner

    def play(self, learner: Learner, steps: int, teacher: _Teacher | None = None) -> Iterator[np.ndarray]:
        """Yield each proposal of ``steps`` rounds, labelled by ``teacher`` (a fresh one if None)."""
        teacher = teacher or _Teacher(self.target, self.start)
        for _ in range(steps):
            x = learner.propose()
            yield x
            learner.feedback(teacher.label(x))


def _raises(error: type[BaseException], action: Callable[[], Any]) -> bool:
    try:
        action()
    except error:
        return True
    return False


def _check_call_order(harness: _Harness) -> None:
    learner = harness.make()
    if harness.name is not None and learner.name != learners.resolve(harness.name):
        _fail("call_order", f"the learner is named {learner.name!r}, not {harness.name!r}")
    if not _raises(ProtocolError, lambda: learner.feedback("good")):
        _fail("call_order", "feedback() with nothing pending was accepted")
    learner.propose()
    if not _raises(ProtocolError, learner.propose):
        _fail("call_order", "propose() twice without feedback() was accepted")
    if not _raises(ProtocolError, lambda: learner.feedback("great")):
        _fail("call_order", "the unknown label 'great' was accepted")
    for label in (*LABELS, None):
        if learner.pending is None:
            learner.propose()
        learner.feedback(label)
    if learner.steps != len(LABELS) + 1:
        _fail("call_order", f"steps is {learner.steps} after {len(LABELS) + 1} rounds")


def _same(one: list[np.ndarray], other: list[np.ndarray]) -> bool:
    return len(one) == len(other) and all(np.array_equal(a, b) for a, b in zip(one, other))


def _check_determinism(harness: _Harness) -> None:
    first = list(harness.play(harness.make(), _STEPS))
    if not _same(first, list(harness.play(harness.make(), _STEPS))):
        _fail("determinism", "the same seed gave different proposals")
    if _same(first, list(harness.play(harness.make(seed=harness.seed + 1), _STEPS))):
        _fail("determinism", "another seed gave the same proposals")


def _stored(state: dict[str, Any]) -> dict[str, Any]:
    tree, _ = loads(dumps(state, "learner", 1), "learner", [1])
    return tree


def _check_round_trip(harness: _Harness) -> None:
    for pending in (False, True):
        teacher = _Teacher(harness.target, harness.start)
        original = harness.make(repair=_repair)
        for _ in harness.play(original, _STEPS // 2, teacher):
            pass
        if pending:
            original.propose()
        restored = harness.restore(_stored(original.state_dict()), _repair)
        if not np.array_equal(restored.best(), original.best()):
            _fail("round_trip", f"a restored learner (pending={pending}) has another best()")
        if pending:
            if restored.pending is None or not np.array_equal(restored.pending, original.pending):
                _fail("round_trip", "a restored learner lost its pending proposal")
            label = teacher.label(original.pending)
            original.feedback(label)
            restored.feedback(label)
        twin = copy.deepcopy(teacher)
        ahead = list(harness.play(original, _STEPS // 2, teacher))
        if not _same(ahead, list(harness.play(restored, _STEPS // 2, twin))):
            _fail("round_trip", f"a restored learner (pending={pending}) did not continue identically")
        if not np.array_equal(restored.best(), original.best()):
            _fail("round_trip", f"a restored learner (pending={pending}) ended with another best()")


def _feasible(x: np.ndarray, dim: int) -> bool:
    x = np.asarray(x)
    return (x.shape == (dim,) and bool(np.all(np.isfinite(x))) and bool(np.all((x >= 0.0) & (x <= 1.0)))
            and np.allclose(_repair(x), x, rtol=0.0, atol=1e-12))


def _check_repair(harness: _Harness) -> None:
    learner = harness.make(repair=_repair)
    for step, x in enumerate(harness.play(learner, _STEPS), start=1):
        if not _feasible(x, harness.dim):
            _fail("repair", f"proposal {step} {np.round(x, 4).tolist()} is outside the box or infeasible")
        if not _feasible(learner.best(), harness.dim):
            _fail("repair", f"best() before feedback {step} is outside the box or infeasible")
    if not _feasible(learner.best(), harness.dim):
        _fail("repair", "best() is outside the box or infeasible")


def _check_bad_options(harness: _Harness) -> None:
    dim = harness.dim
    cases: dict[str, Callable[[], Any]] = {
        "dim=0": lambda: harness.cls(dim=0, start=np.zeros(0), seed=0),
        "a start of the wrong shape": lambda: harness.cls(dim=dim, start=np.full(dim + 1, 0.5), seed=0),
        "a start with NaN": lambda: harness.cls(dim=dim, start=np.full(dim, math.nan), seed=0),
    }
    for option, parameter in options_of(harness.cls).items():
        for value in bad_values(parameter):
            cases[f"{option}={value!r}"] = lambda o=option, v=value: harness.make(**{o: v})
    for what, build in cases.items():
        if not _raises(ValueError, build):
            _fail("bad_options", f"{what} was not refused with ValueError")
    if not _raises(TypeError, lambda: harness.make(no_such_option=1)):
        _fail("bad_options", "an unknown option was not refused with TypeError")


def _check_options(harness: _Harness) -> None:
    expected = set(options_of(harness.cls))
    try:
        options = harness.make().options()
    except Exception as error:  # noqa: BLE001 - any failure of options() breaks the rule
        _fail("options", f"options() failed ({type(error).__name__}: {error})")
    if set(options) != expected:
        missing, extra = sorted(expected - set(options)), sorted(set(options) - expected)
        _fail("options", f"options() lacks {missing} and has extra {extra} against the constructor")
    try:
        rebuilt = harness.make(**options).options()
    except (TypeError, ValueError) as error:
        _fail("options", f"the learner cannot be rebuilt from its options() ({error})")
    if _stored({"options": rebuilt}) != _stored({"options": options}):
        _fail("options", "a learner rebuilt from options() reports other options")


def _members(protocol: type) -> tuple[str, ...]:
    return tuple(name for name in vars(protocol) if not name.startswith("_"))


def _check_abilities(harness: _Harness) -> None:
    learner = harness.make()
    for ability in ABILITIES:
        present = [name for name in _members(ability) if hasattr(learner, name)]
        declared = ability in harness.cls.__mro__
        if present and len(present) < len(_members(ability)):
            _fail("abilities", f"has {present} of {ability.__name__} but not all of its members")
        if present and not declared:
            _fail("abilities", f"has the members of {ability.__name__} without declaring it (subclass the Protocol)")
    if isinstance(learner, CrossContextQueue):
        _check_cross_context_queue(harness)


def _check_cross_context_queue(harness: _Harness) -> None:
    learner = harness.make()
    if learner.last_prototype is not None:
        _fail("abilities", "last_prototype is set before any feedback")
    for _ in harness.play(learner, _STEPS):
        pass
    key = learner.last_prototype
    value = None if key is None else learner.prototype_value(key)
    if value is None or not math.isfinite(value):
        _fail("abilities", f"the last prototype {key!r} has no finite value")
    moved = learner.propagate(key, value + 1.0)
    if moved is None or moved != learner.prototype_value(key) or not moved > value:
        _fail("abilities", "propagate() towards a higher value did not raise the prototype's value")


_RUNNERS = {"call_order": _check_call_order, "determinism": _check_determinism, "round_trip": _check_round_trip,
            "repair": _check_repair, "bad_options": _check_bad_options, "options": _check_options,
            "abilities": _check_abilities}


def check_learner(learner: str | type[Learner], dim: int = 3, seed: int = 0) -> tuple[str, ...]:
    """Run every check of the module docstring on one learner.

    Parameters
    ----------
    learner : str or type
        A registry name (:func:`babbler.learners.names`, or ``"default"``), or a
        :class:`~babbler.learners.base.Learner` subclass not registered.
    dim : int >= 2, default 3
        Dimension of the action box the checks use.
    seed : int >= 0, default 0
        Seed of the learner and of the scripted teacher's target and start.

    Returns
    -------
    tuple of str
        The names of the checks passed (:data:`CHECKS`).

    Raises
    ------
    ValueError
        If ``learner`` is not a registered name nor a Learner subclass, or ``dim < 2``.
    LearnerCheckError
        On the first failed check; the message names it.
    """
    if isinstance(learner, str):
        if not learners.is_known(learner):
            raise ValueError(f"unknown learner {learner!r}; choose one of {', '.join(learners.names())}")
        name: str | None = learner
        cls = type(learners.create(learner, dim=dim, start=np.full(dim, 0.5), seed=seed))
    elif isinstance(learner, type) and issubclass(learner, Learner):
        name, cls = None, learner
    else:
        raise ValueError(f"check_learner needs a registry name or a Learner subclass, got {learner!r}")
    if dim < 2:
        raise ValueError(f"dim must be >= 2 (the test repair couples two coordinates), got {dim!r}")
    harness = _Harness(name, cls, dim, seed)
    for check in CHECKS:
        _RUNNERS[check](harness)
    return CHECKS

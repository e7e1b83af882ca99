"""The ask/tell contract (babbler.learners.base): check_learner over every registered learner, and that
each of its checks catches a learner breaking its rule."""

from __future__ import annotations

import math
import re
from typing import Any

import numpy as np
import pytest

from babbler import learners
from babbler.learners import check
from babbler.learners.abilities import CrossContextQueue
from babbler.learners.base import Learner, clip_to_box


@pytest.mark.parametrize("name", [*learners.names(), "default"])
def test_every_registered_learner_passes_every_check(name):
    assert check.check_learner(name) == check.CHECKS


def test_check_learner_refuses_what_is_not_a_learner():
    with pytest.raises(ValueError, match="unknown learner"):
        check.check_learner("nobody")
    with pytest.raises(ValueError, match="Learner subclass"):
        check.check_learner(dict)


def test_options_and_their_bad_values_come_from_the_signature():
    options = check.options_of(learners.create("cmaes", 2, np.full(2, 0.5), 0).__class__)
    assert list(options) == ["sigma0", "popsize"]
    assert [str(v) for v in check.bad_values(options["sigma0"])] == ["no such value", "nan"]
    assert [str(v) for v in check.bad_values(options["popsize"])] == ["no such value", "nan"]


class Walker(Learner):
    """A small learner that keeps the contract: a seeded random walk that steps back after a Bad."""

    name = "walker"

    def __init__(self, dim: int, start: np.ndarray, seed: int, repair=None, *, step: float = 0.1) -> None:
        super().__init__(dim, start, seed, repair)
        if not (isinstance(step, (int, float)) and math.isfinite(step) and step > 0):
            raise ValueError(f"step must be a number > 0, got {step!r}")
        self.step = float(step)
        self.rng = np.random.default_rng(self.seed)
        self.point = self.start.copy()

    def options(self) -> dict[str, Any]:
        return {"step": self.step}

    def _propose(self) -> np.ndarray:
        return self.point + self.step * self.rng.standard_normal(self.dim)

    def _feedback(self, x: np.ndarray, label) -> None:
        if label != "bad":
            self.point = x

    def best(self) -> np.ndarray:
        return clip_to_box(self.point, self.repair)

    def _state(self) -> dict[str, Any]:
        return {"rng": self.rng.bit_generator.state, "point": self.point.copy()}

    def _load_state(self, state: dict[str, Any]) -> None:
        self.rng.bit_generator.state = state["rng"]
        self.point = np.array(state["point"], dtype=np.float64)


class ProposesTwice(Walker):
    def propose(self) -> np.ndarray:
        self._pending = None
        return super().propose()


class Unseeded(Walker):
    def _propose(self) -> np.ndarray:
        return self.point + self.step * np.random.default_rng().standard_normal(self.dim)


class IgnoresSeed(Walker):
    def __init__(self, dim: int, start: np.ndarray, seed: int, repair=None, *, step: float = 0.1) -> None:
        super().__init__(dim, start, seed, repair, step=step)
        self.rng = np.random.default_rng(0)


class ForgetsItsGenerator(Walker):
    def _state(self) -> dict[str, Any]:
        return {"point": self.point.copy()}

    def _load_state(self, state: dict[str, Any]) -> None:
        self.point = np.array(state["point"], dtype=np.float64)


class UnrepairedBest(Walker):
    def best(self) -> np.ndarray:
        return np.linspace(1.0, 0.0, self.dim)  # the first coordinate above the second: infeasible


class AcceptsAnyStep(Walker):
    def __init__(self, dim: int, start: np.ndarray, seed: int, repair=None, *, step: Any = 0.1) -> None:
        Learner.__init__(self, dim, start, seed, repair)
        self.step = 0.1
        self.rng = np.random.default_rng(self.seed)
        self.point = self.start.copy()


class HidesItsOptions(Walker):
    def options(self) -> dict[str, Any]:
        return {}


class HalfAQueue(Walker):
    last_prototype = None

    def propagate(self, key, upstream):
        return None


class UndeclaredQueue(HalfAQueue):
    def prototype_value(self, key):
        return None


class BrokenQueue(UndeclaredQueue, CrossContextQueue):
    """Declares the ability, but never has a prototype."""


def test_a_learner_that_keeps_the_contract_passes():
    assert check.check_learner(Walker) == check.CHECKS


@pytest.mark.parametrize("broken, rule, says", [
    (ProposesTwice, "call_order", "propose() twice"),
    (Unseeded, "determinism", "same seed gave different"),
    (IgnoresSeed, "determinism", "another seed gave the same"),
    (ForgetsItsGenerator, "round_trip", "did not continue identically"),
    (UnrepairedBest, "repair", "best()"),
    (AcceptsAnyStep, "bad_options", "step="),
    (HidesItsOptions, "options", "lacks ['step']"),
    (HalfAQueue, "abilities", "not all of its members"),
    (UndeclaredQueue, "abilities", "without declaring it"),
    (BrokenQueue, "abilities", "no finite value"),
], ids=lambda value: value.__name__ if isinstance(value, type) else None)
def test_each_check_catches_a_learner_breaking_its_rule(broken, rule, says):
    with pytest.raises(check.LearnerCheckError, match=f"^check_learner: {rule}: .*{re.escape(says)}"):
        check.check_learner(broken)


"""check_teacher over every registered teacher, and that it catches a teacher that breaks the contract."""

from __future__ import annotations

import numpy as np
import pytest

from babbler.teachers import check, family
from babbler.teachers.listener import SILENT_DISTANCE, ListenerPercept
from babbler.teachers.percepts import DriftingBoxPercept
from babbler.teachers.st1 import euclidean


@pytest.mark.parametrize("name", family.names())
def test_every_registered_teacher_passes_every_check(name):
    assert check.check_teacher(name) == check.CHECKS


def test_check_teacher_refuses_an_unknown_name():
    with pytest.raises(ValueError, match="unknown teacher"):
        check.check_teacher("nobody")


class ForgetfulDrift(DriftingBoxPercept):
    """A drifting target that forgets where it drifted to when stored."""

    def state_dict(self):
        return {}

    def load_state_dict(self, state):
        pass


def _forgetful(target, rng, options):
    return ForgetfulDrift(euclidean, target, rng, rate=0.05), None


def test_check_teacher_catches_a_state_that_does_not_round_trip(monkeypatch):
    monkeypatch.setitem(family._REGISTRY, "forgetful", family._Entry(_forgetful))
    with pytest.raises(check.TeacherCheckError, match="round_trip"):
        check.check_teacher("forgetful")


class PeekingListener(ListenerPercept):
    """A listener that gives up on the sound when the action is not a real point: it reads the action."""

    def distance(self, utterance):
        if not np.all(np.isfinite(utterance.action)):
            return SILENT_DISTANCE
        return super().distance(utterance)


def _peeking(target, rng, options):
    percept, voice = family._listener(target, rng, options)
    return PeekingListener(percept.target, percept.weights), voice


def test_check_teacher_catches_a_listener_that_reads_the_action(monkeypatch):
    monkeypatch.setitem(family._REGISTRY, "peeking", family._Entry(_peeking, ("voice", "weights")))
    with pytest.raises(check.TeacherCheckError, match="perception"):
        check.check_teacher("peeking")

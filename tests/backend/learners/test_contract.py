"""The ask/tell contract (babbler.learners.base), checked on every registered learner."""

from __future__ import annotations

import numpy as np
import pytest

from babbler import learners
from babbler.learners.base import ProtocolError


@pytest.mark.parametrize("name", learners.names())
def test_propose_and_feedback_strictly_alternate_with_known_labels(name):
    learner = learners.create(name, dim=2, start=np.full(2, 0.5), seed=0)
    with pytest.raises(ProtocolError):
        learner.feedback("good")
    learner.propose()
    with pytest.raises(ProtocolError):
        learner.propose()
    with pytest.raises(ProtocolError):
        learner.feedback("great")

"""The noisy channel between an exact judge and the learner's ear.

ST-1 errors (``/work/shared/reference/st1.md``): with probability ``error`` the spoken
label is replaced by one of the two other labels, each with probability 1/2. Beyond
ST-1, a channel may also *abstain* (no reward reaches the learner: label ``None``)
with probability ``abstain``; abstention is decided after the error, so it hides
right and wrong labels alike. (A reward *delay* is a matter of timing, handled by
whoever schedules the utterances, not by the channel.)

Pairing: every call consumes exactly three uniforms from ``rng`` whatever the rates,
so two channels with the same stream but different ``error``/``abstain`` see the same
random draws: the runs at 0% and at 25% error differ only where an error fires.
"""

from __future__ import annotations

import numpy as np

from babbler import validation
from babbler.learners.base import LABELS


class NoisyChannel:
    """Turns true labels into spoken ones.

    Parameters
    ----------
    error : float in [0, 1]
        Probability that the spoken label is one of the two wrong labels.
    rng : numpy.random.Generator
        Source of the noise (three uniforms per label).
    abstain : float in [0, 1], default=0
        Probability that nothing is said (returns ``None``).
    """

    def __init__(self, error: float, rng: np.random.Generator, abstain: float = 0.0) -> None:
        self.error = validation.rate(error, "error")
        self.abstain = validation.rate(abstain, "abstain")
        if not isinstance(rng, np.random.Generator):
            raise TypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
        self.rng = rng

    def speak(self, true_label: str) -> str | None:
        """The label the learner hears for ``true_label`` ("good"/"none"/"bad"), or None."""
        if true_label not in LABELS:
            raise ValueError(f"true_label must be one of {LABELS}, got {true_label!r}")
        flip, which, silent = self.rng.random(3)
        spoken = true_label
        if flip < self.error:
            others = [label for label in LABELS if label != true_label]
            spoken = others[0] if which < 0.5 else others[1]
        if silent < self.abstain:
            return None
        return spoken

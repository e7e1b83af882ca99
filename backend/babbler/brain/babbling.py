"""The developmental prior a robot's learners start with: babble near the rest posture.

A new context's learner starts at the voice's rest posture (:attr:`babbler.body.Body.rest_action`)
and expects the wanted sound near it: each control gets a half-width :data:`BABBLING_WIDTHS` (unit-box
units) around the rest posture, holding :data:`BABBLING_MASS` of the prior; the rest still covers
the whole box, so nothing is out of reach. The vocal-tract resonances get wide windows (f1, f2 0.30:
the span of a vowel triangle; f3, f4 0.15), f0 a narrower one (0.10: intonation), and the glottal,
pressure, lip and velum controls narrow ones (0.05: the habitual modal, oral voice). The widths come
from the controls' physiology, not from any teacher's targets.

For PBR, with the prior come the homing test every :data:`HOME_EVERY` utterances
(:mod:`babbler.learners.bisection.homing`) and the robot's placement models :data:`ROBOT_MODEL_PRIOR`
(interior, faces, vertex: a vocal tract's reference point is its rest posture, not the box's middle).
The preference learner (the robot's default) takes the prior as a window prior over where the
wanted sound lies (:class:`babbler.learners.preference.prior.WindowPrior`), PBR as its cut prior
with the homing test and the placement models; DUDC, HCGS and CMA-ES explore as the thesis or their
authors describe. Why, and what it was measured to change: ``docs/decisions/babbling-prior.md``.
"""

from __future__ import annotations

from typing import Any

from babbler import learners
from babbler.mouth.hl_space import CONTROLS

# The learner a robot's contexts get when none is named ("default"): the project's default, with the
# babbling prior below (measured against the robot's teachers in docs/learning.md).
ROBOT_LEARNER = learners.DEFAULT


def robot_learner(name: str) -> str:
    """The registry name a robot's learner ``name`` stands for: ``"default"`` is :data:`ROBOT_LEARNER`."""
    return ROBOT_LEARNER if name == "default" else name


BABBLING_WIDTHS: dict[str, float] = {
    "f0": 0.10, "f1": 0.30, "f2": 0.30, "f3": 0.15, "f4": 0.15,
    "ag": 0.05, "ap": 0.05, "ps": 0.05, "al": 0.05, "an": 0.05,
}
BABBLING_MASS = 0.9
HOME_EVERY = 10  # utterances between homing tests (babbler.learners.bisection.homing), doubling after each failure
ROBOT_MODEL_PRIOR = (0.4, 0.2, 0.4)  # interior, faces, vertex: the default learner's placement models in a robot


def learner_options(learner: str, babbling: bool) -> dict[str, Any]:
    """Keyword options for a new context's ``learner``: the babbling prior if ``babbling``, for a learner
    that takes one (PBR and the preference learner), and PBR's placement models and homing (others: none)."""
    options: dict[str, Any] = {}
    if learner == "pbr":
        options["model_prior"] = ROBOT_MODEL_PRIOR
        if babbling:
            options["home_every"] = HOME_EVERY
    if babbling and learner in ("pbr", "preference"):
        options.update(prior_width=tuple(BABBLING_WIDTHS[c.name] for c in CONTROLS), prior_mass=BABBLING_MASS)
    return options

"""The developmental prior a robot's learners start with: babble near the rest posture.

A new context's learner starts at the voice's rest posture (:attr:`babbler.body.Body.rest_action`).
Its prior over where the wanted sound lies is *not* the whole HL box: an infant's babbling
varies the vocal tract's resonances widely while phonation stays habitual. So each control
gets a half-width around the rest posture (unit-box units; the rest of the prior mass,
``1 - BABBLING_MASS``, still covers the whole box, so nothing is out of reach):

======  =====  ==============================================================
f0      0.10   ±45 Hz: intonation, not vowel quality
f1, f2  0.30   ±336 Hz / ±825 Hz: the span of a vowel triangle
f3, f4  0.15   ±540 Hz / ±390 Hz
ag..an  0.05   glottal areas, pressure, lips, velum: the habitual (modal, oral) voice
======  =====  ==============================================================

Why it matters (measured with the ST-1 rules on the child voice, 3 seeds per vowel): under
an HL-distance teacher the default learner reaches 1/20 of the start distance in 41–67
answers with this prior instead of 84–96 with a uniform one, and its first ten answers stay
at 0.37–0.49 from the target instead of 1.7 (the uniform prior's first cuts cross the whole
box). Under the listening teacher, far moves land on perceptual plateaus — silence (low ag
or ps), nasality (an above 0.2) — where every answer is a tie, "None", which a comparison
learner reads as "keep going".

With this prior the default learner sizes its shortest move by the quartile range rather than
the standard deviation (the thin tail over the whole box inflates the sd several-fold, and
moves of 0.4-0.6 in a glottal area went straight into silence). Under the listening teacher
(600 answers, child voice, 2 seeds per vowel) the mean distance of the last 50 answers went
from 3.4-12.8 (5 of 10 runs ended on a silent or nasal plateau) to 0.5-4.2 (none did).

With the prior comes the *homing test* (:mod:`babbler.learners.bisection.homing`): every
``HOME_EVERY`` utterances (doubling after each failure) the learner asks whether its estimate
sounds better with every control that strayed out of its window put back, and if the teacher
agrees twice, forgets what pushed them out. Under the listening teacher the glottal controls,
f0 and ps stray early (far from the vowel a breathier voice sounds closer) and a one-control
move cannot bring them back. Measured with the learner alone (300 answers, child voice, pilot
seeds 100-103, 5 vowels; the median over the 20 episodes of the median judged distance of the
last 50 answers, as a fraction of the rest posture's): 0.43 → 0.10 at 0 % error and 0.81 → 0.30
at 25 %; intervals of 5 and 20 gave the same within noise. Its cost where the target really is
outside the windows (an HL-distance teacher, the vowels with f0, ag, ap +0.2 and ps -0.2): 61.7
→ 60.7 answers to converge at 0 %, 185.5 → 220.2 at 25 % (30 episodes each); with the vowels
themselves 53.7 → 56.7 and 148.3 → 146.0.

The widths are fixed by the controls' physiology, not fitted to any teacher's targets.
Only learners with a ``prior_width`` option use them (the default learner); DUDC and HCGS
explore as the thesis describes.

A robot's default learner also keeps to the placement models interior, faces and vertex
(:data:`ROBOT_MODEL_PRIOR`): the benchmark's "central" model (targets clustered at the middle of
the box) has no meaning for a vocal tract, whose reference point is its rest posture — the
babbling prior's job. Corner search never runs in a robot (it needs a learner without a
feasibility repair, and the mouth's formant order is one).
"""

from __future__ import annotations

from typing import Any

from babbler.mouth.hl_space import CONTROLS

# The learner a robot's contexts get when none is named ("default"). PBR, not the project's box default
# (babbler.learners.DEFAULT): the preference learner has not yet been measured against the robot's
# own teachers (docs/learning.md), and PBR's babbling prior below is what the robot's results rest on.
ROBOT_LEARNER = "pbr"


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
_LEARNERS_WITH_A_PRIOR = frozenset({"pbr"})


def learner_options(learner: str, babbling: bool) -> dict[str, Any]:
    """Keyword options for a new context's ``learner``: the robot's placement models, and the babbling
    prior if ``babbling``, for a learner that takes them (others: none)."""
    if learner not in _LEARNERS_WITH_A_PRIOR:
        return {}
    options: dict[str, Any] = {"model_prior": ROBOT_MODEL_PRIOR}
    if babbling:
        options.update(prior_width=tuple(BABBLING_WIDTHS[c.name] for c in CONTROLS), prior_mass=BABBLING_MASS,
                       home_every=HOME_EVERY)
    return options

"""CMA-ES from comparisons: an outside baseline built on ``cma`` (pycma, Hansen 2016, arXiv 1604.00772).

The scheme of ``/work/shared/reference/learning.md`` §3(c):

- each generation is ``λ/2`` mirrored pairs ``m ± σ y`` (pycma's unconditional mirroring,
  ``CMA_mirrors = λ/2``, ``CMA_mirrormethod = 0``), with ``λ`` pycma's default
  ``4 + ⌊3 ln d⌋`` made even;
- the two members of a pair are uttered back to back, so the second one's label compares
  them: ``"bad"`` (worse than the previous utterance) means the first wins, ``"none"`` or
  ``"good"`` that the second wins; no reward (``None``) leaves the pair tied. The first
  member's label is not used;
- winners get a fitness in [0, 0.5), losers in [1, 1.5) and tied pairs in [0.5, 1), the
  offset inside each band drawn at random, so that pycma's ranking breaks ties at random;
  pycma then does its weighted recombination, step-size adaptation and active covariance
  update as usual. Box handling is pycma's ``bounds = [0, 1]``.

All randomness comes from one ``numpy.random.Generator`` seeded by ``seed`` (handed to pycma
as its ``randn``). (pycma's stochastic rounding of the mirror count also draws one number
per generation from numpy's global generator; with ``λ/2`` mirrors that count is a whole
number, so the draw never changes anything.) A pycma object cannot be
stored in Babbler's files, so :meth:`~babbler.learners.base.Learner.state_dict` keeps the
label history and restoring replays it: the same seed and labels rebuild the same state.
Restoring therefore costs one pass over the history.
"""

from __future__ import annotations

import math
import warnings
from typing import Any

import numpy as np

from babbler.learners._rng import make_rng
from babbler.learners.base import Label, Learner, Repair, check_label, clip_to_box

DEFAULT_SIGMA0 = 0.3


def default_popsize(dim: int) -> int:
    """pycma's default population ``4 + ⌊3 ln dim⌋``, rounded up to an even number."""
    popsize = 4 + int(3 * math.log(dim))
    return popsize + popsize % 2


class CMAES(Learner):
    """CMA-ES on mirrored-pair comparisons (see the module docstring).

    Parameters
    ----------
    dim, start, seed, repair : see :class:`~babbler.learners.base.Learner`
    sigma0 : float > 0, default 0.3
        Initial step size, in box units.
    popsize : even int >= 2 or None
        ``λ``; None for :func:`default_popsize`.
    """

    name = "cmaes"

    def __init__(self, dim: int, start: np.ndarray, seed: int, repair: Repair | None = None,
                 sigma0: float = DEFAULT_SIGMA0, popsize: int | None = None) -> None:
        super().__init__(dim, start, seed, repair)
        sigma0 = float(sigma0)
        if not math.isfinite(sigma0) or sigma0 <= 0:
            raise ValueError(f"sigma0 must be a finite number > 0, got {sigma0!r}")
        if popsize is None:
            popsize = default_popsize(self.dim)
        if not isinstance(popsize, (int, np.integer)) or isinstance(popsize, bool) or popsize < 2 or popsize % 2:
            raise ValueError(f"popsize must be an even integer >= 2, got {popsize!r}")
        self.sigma0 = sigma0
        self.popsize = int(popsize)
        self._reset()

    def _randn(self, rows: int, columns: int) -> np.ndarray:
        return self._rng.standard_normal((rows, columns))

    def _reset(self) -> None:
        with warnings.catch_warnings():
            # Without matplotlib pycma warns on import that it cannot plot; with it (the bench plots) it imports
            # pyplot once per process (about 0.7 s). The learner never plots either way.
            warnings.simplefilter("ignore")
            import cma

        self._rng = make_rng(self.seed)
        options = {
            "bounds": [0.0, 1.0], "popsize": self.popsize, "CMA_mirrors": self.popsize // 2,
            "CMA_mirrormethod": 0, "randn": self._randn, "seed": None, "verbose": -9, "verb_log": 0,
            "verb_disp": 0, "tolx": 0.0, "tolfun": 0.0, "tolfunhist": 0.0, "tolflatfitness": math.inf,
            "tolstagnation": math.inf, "maxiter": math.inf, "maxfevals": math.inf,
        }
        with warnings.catch_warnings():
            # pycma warns that λ/2 mirrors leave few unmirrored samples; that is the scheme.
            warnings.simplefilter("ignore")
            self._es = cma.CMAEvolutionStrategy(self.start.tolist(), self.sigma0, options)
        self._generation: list[np.ndarray] = []
        self._fitness: list[float] = []
        self._labels: list[Label] = []
        self._asked = False

    def _propose(self) -> np.ndarray:
        if not self._generation:
            self._generation = [np.asarray(x, dtype=np.float64) for x in self._es.ask()]
        self._asked = True
        return self._generation[len(self._fitness)].copy()

    def _feedback(self, x: np.ndarray, label: Label) -> None:
        del x  # pycma is told its own candidates; the label judged their clipped, repaired form
        self._asked = False
        self._labels.append(label)
        if len(self._labels) % 2 == 1:
            self._fitness.append(math.nan)
            return
        offsets = self._rng.random(2) * 0.5
        if label is None:
            bands = (0.5, 0.5)
        elif label == "bad":
            bands = (0.0, 1.0)
        else:
            bands = (1.0, 0.0)
        self._fitness[-1] = bands[0] + offsets[0]
        self._fitness.append(bands[1] + offsets[1])
        if len(self._fitness) == len(self._generation):
            self._es.tell(self._generation, self._fitness)
            self._generation, self._fitness = [], []

    def best(self) -> np.ndarray:
        """pycma's distribution mean, inside the box (and repaired)."""
        return clip_to_box(np.asarray(self._es.gp.pheno(self._es.mean), dtype=np.float64), self.repair)

    def _state(self) -> dict[str, Any]:
        return {"labels": list(self._labels), "asked": self._asked}

    def _load_state(self, state: dict[str, Any]) -> None:
        labels = [check_label(label) for label in state["labels"]]
        self._reset()
        for label in labels:
            self._feedback(clip_to_box(self._propose(), self.repair), label)
        if state["asked"]:
            self._propose()

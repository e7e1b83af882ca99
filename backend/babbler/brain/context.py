"""The robot's context: what it heard in the last second plus where its mouth is.

Thesis §4.2.2: the 715 ear values and the 10 mouth values must weigh equally in the
context whatever their number and scale, so each *set* is normalised by its variance.
Here each block ``b`` is multiplied by ``s_b = sqrt(share_b / V_b)``, where ``V_b`` is
the block's total variance (the sum of its per-dimension running variances) and
``share_b = 725 / 2``: after scaling, both blocks have the same total variance and a
whole context has an average per-dimension variance of 1 (total variance 725). Each block
is first centred on a FIXED reference (the ear on the calibration mean, the mouth on the
robot's rest posture), never on a running mean: a moving centre would shift every stored
prototype relative to new queries. With fixed centres a small drift of a scale moves
contexts by only a small fraction of their spread.

Units that follow: two independent random contexts are about ``sqrt(2 · 725) ≈ 38`` apart; the
IHDR novelty threshold :attr:`babbler.brain.brain.BrainConfig.delta` lives in these units. The
statistics start from a prior (thesis: "the variance of both the sets is estimated by simulation
data") worth ``prior_weight`` observations, and then follow only the contexts that become new
prototypes (thesis: "in later course this can be done on the fly"); statistics and centres are
saved with the brain. Why only new prototypes, and why the prior weighs 2000 observations:
``docs/decisions/context-normalisation.md``.

The ear block is the ear vector read through a named view (:mod:`babbler.ear.request`):
a new brain hears the all-pole envelope of the request's voiced part (``"voiced-envelope"``),
one saved with the first request view its mean cepstrum (``"voiced-mean"``), a brain saved
before views existed the raw frames (``"frames"``); the view is saved with the statistics,
which are in its units (``docs/decisions/one-vowel-one-context.md``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from babbler.ear.request import LEGACY_VIEW, ear_view

EAR_DIM = 715
MOUTH_DIM = 10
CONTEXT_DIM = EAR_DIM + MOUTH_DIM
_VARIANCE_FLOOR = 1e-12


class RunningVariance:
    """Welford's running mean and per-dimension variance, seeded by a weighted prior.

    Parameters
    ----------
    prior_mean : (dim,)
        the prior's mean.
    prior_variance : (dim,)
        the prior's per-dimension variance (>= 0).
    prior_weight
        how many observations the prior counts as (> 0).
    """

    def __init__(self, prior_mean: np.ndarray, prior_variance: np.ndarray, prior_weight: float) -> None:
        if prior_weight <= 0:
            raise ValueError(f"prior_weight must be > 0, got {prior_weight}")
        self.count = float(prior_weight)
        self.mean = np.array(prior_mean, dtype=np.float64)
        self.m2 = np.array(prior_variance, dtype=np.float64) * self.count

    def observe(self, x: np.ndarray) -> None:
        """Add one observation (dim,)."""
        self.count += 1.0
        delta = x - self.mean
        self.mean += delta / self.count
        self.m2 += delta * (x - self.mean)

    @property
    def variance(self) -> np.ndarray:
        """(dim,) population variance of everything observed, prior included."""
        return self.m2 / self.count

    def state_dict(self) -> dict[str, Any]:
        return {"count": self.count, "mean": self.mean.copy(), "m2": self.m2.copy()}

    @classmethod
    def from_state_dict(cls, state: dict[str, Any], dim: int) -> "RunningVariance":
        mean = np.asarray(state["mean"], dtype=np.float64)
        m2 = np.asarray(state["m2"], dtype=np.float64)
        count = float(state["count"])
        if mean.shape != (dim,) or m2.shape != (dim,):
            raise ValueError(f"running-variance arrays must have shape ({dim},)")
        if not (np.isfinite(count) and count > 0 and np.all(np.isfinite(mean)) and np.all(np.isfinite(m2))
                and np.all(m2 >= 0)):
            raise ValueError("running-variance statistics must be finite, with count > 0 and m2 >= 0")
        stats = cls(mean, np.zeros(dim), 1.0)
        stats.count, stats.m2 = count, m2.copy()
        return stats


class ContextNormalizer:
    """Builds the 725-D normalised context from an ear vector and a mouth vector.

    Parameters
    ----------
    ear_prior : tuple of two (715,) arrays
        (mean, variance) of ear vectors from calibration; the mean
        is also the ear block's fixed centre.
    mouth_prior : tuple of two (10,) arrays
        (mean, variance) of mouth vectors (unit-box HL coordinates).
    prior_weight
        observations the priors count as.
    mouth_center : (10,)
        the mouth block's fixed centre (the rest posture); defaults to
        the prior mean.
    ear_view
        name of the view the ear vector is read through
        (:data:`babbler.ear.request.EAR_VIEWS`); the ear prior is in its units.
    """

    def __init__(
        self,
        ear_prior: tuple[np.ndarray, np.ndarray],
        mouth_prior: tuple[np.ndarray, np.ndarray],
        prior_weight: float = 2000.0,
        mouth_center: np.ndarray | None = None,
        ear_view: str = LEGACY_VIEW,
    ) -> None:
        self._set_view(ear_view)
        self.ear = RunningVariance(ear_prior[0], ear_prior[1], prior_weight)
        self.mouth = RunningVariance(mouth_prior[0], mouth_prior[1], prior_weight)
        self.ear_center = np.array(ear_prior[0], dtype=np.float64)
        self.mouth_center = np.array(mouth_prior[0] if mouth_center is None else mouth_center, dtype=np.float64)

    def _set_view(self, name: str) -> None:
        self.ear_view = name
        self._view = ear_view(name)

    @staticmethod
    def _scale(stats: RunningVariance) -> float:
        return float(np.sqrt((CONTEXT_DIM / 2.0) / max(float(stats.variance.sum()), _VARIANCE_FLOOR)))

    @property
    def scales(self) -> tuple[float, float]:
        """(ear scale, mouth scale): the factors applied to each block."""
        return self._scale(self.ear), self._scale(self.mouth)

    def observe(self, ear: np.ndarray, mouth: np.ndarray) -> None:
        """Update the running statistics with one heard context (the ear's only if the view heard sound)."""
        if not self._view.is_silent(ear):
            self.ear.observe(self._view.read(ear))
        self.mouth.observe(mouth)

    def normalize(self, ear: np.ndarray, mouth: np.ndarray) -> np.ndarray:
        """(725,) float64: ``[(view(ear) - c_ear) · s_ear, (mouth - c_mouth) · s_mouth]``."""
        ear_scale, mouth_scale = self.scales
        return np.concatenate([(self._view.read(ear) - self.ear_center) * ear_scale,
                               (np.asarray(mouth, dtype=np.float64) - self.mouth_center) * mouth_scale])

    def state_dict(self) -> dict[str, Any]:
        return {"ear": self.ear.state_dict(), "mouth": self.mouth.state_dict(),
                "ear_center": self.ear_center.copy(), "mouth_center": self.mouth_center.copy(),
                "ear_view": self.ear_view}

    @classmethod
    def from_state_dict(cls, state: dict[str, Any]) -> "ContextNormalizer":
        normalizer = cls.__new__(cls)
        view = state.get("ear_view", LEGACY_VIEW)  # absent in brains saved before the views
        if not isinstance(view, str):
            raise ValueError("ear_view must be a view name")
        normalizer._set_view(view)
        normalizer.ear = RunningVariance.from_state_dict(state["ear"], EAR_DIM)
        normalizer.mouth = RunningVariance.from_state_dict(state["mouth"], MOUTH_DIM)
        for name, dim in (("ear_center", EAR_DIM), ("mouth_center", MOUTH_DIM)):
            center = np.asarray(state[name], dtype=np.float64)
            if center.shape != (dim,) or not np.all(np.isfinite(center)):
                raise ValueError(f"{name} must be finite with shape ({dim},)")
            setattr(normalizer, name, center.copy())
        return normalizer

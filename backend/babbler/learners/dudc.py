"""DUDC — Direct Update on Direction Cosines (Joshi 2003, §5.1).

The learner keeps one *current point* ``p``, one unit vector of direction cosines
``Ψ`` and one step size ``δ``. Each attempt is ``x = p + δ·Ψ'``, where ``Ψ'`` is an
EMMP perturbation of ``Ψ`` (Exploration with Maturation with Multidimensional
Perturbation, eqs. 5.1–5.4)::

    κ  = ln(1 + ι / 40)                 (eq. 5.1, ι = iterations since the last restart)
    Ω  = ε + κ·Ψ,  ε ~ U[-1, 1]^d       (eq. 5.2)
    ξ  = |Ω|                            (eq. 5.3)
    Ψ' = Ω / ξ                          (eq. 5.4)

and the teacher's label ``r`` shapes the direction by ``Ψ ← Ψ + α·r·(Ψ' − Ψ)``
(eq. 5.5, α = 0.1). Coarse-to-fine: ``δ`` halves on every Good (Good is *absolute*,
§5.1.3: "close enough at this level, the step size can be reduced"); the reversible
step-size rule of §5.1.2 doubles ``δ`` (capped) and restarts EMMP when too many Bads
have accumulated, so that one spurious Good cannot freeze the search.

The defaults resolve what the thesis leaves open (the rewards for Good / None / Bad, whether the
point moves after a Bad, the initial δ, the Bad threshold, what a blocked move means) as the
project's reference study did (its learning.md §4, "frozen settings"); each is an option. The choices, the
thesis text behind each, and the pilots: ``docs/decisions/dudc-choices.md``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from babbler.learners._rng import load_rng_state, make_rng, rng_state
from babbler.learners.base import Label, Learner, Repair, check_flag

__all__ = ["DUDC", "emmp_direction", "maturity", "update_direction"]

_MOVES = ("revert", "walk", "silent")
_DIRECTIONS = ("intended", "executed")
_BLOCKED = 1e-12


def maturity(iota: float, scale: float = 40.0) -> float:
    """The maturity ``κ = ln(1 + ι / scale)`` of eq. 5.1 (``ι >= 0`` iterations; thesis scale 40)."""
    if iota < 0 or scale <= 0:
        raise ValueError(f"maturity needs iota >= 0 and scale > 0, got iota={iota!r}, scale={scale!r}")
    return math.log1p(iota / scale)


def emmp_direction(psi: np.ndarray, kappa: float, epsilon: np.ndarray) -> np.ndarray:
    """EMMP perturbation ``Ψ' = (ε + κΨ) / |ε + κΨ|`` (eqs. 5.2–5.4).

    Parameters
    ----------
    psi : (d,) float64, current direction cosines (unit norm)
    kappa : float >= 0, maturity (eq. 5.1): 0 = pure exploration, large = exploit Ψ
    epsilon : (d,) float64, uniform noise in [-1, 1]

    Returns
    -------
    (d,) float64 of unit norm (Ψ itself in the measure-zero case ``Ω = 0``).
    """
    omega = np.asarray(epsilon, dtype=np.float64) + kappa * np.asarray(psi, dtype=np.float64)  # eq. 5.2
    xi = float(np.linalg.norm(omega))  # eq. 5.3
    if xi == 0.0:
        return np.array(psi, dtype=np.float64)
    return omega / xi  # eq. 5.4


def update_direction(psi: np.ndarray, psi_prime: np.ndarray, alpha: float, reward: float) -> np.ndarray:
    """Eq. 5.5 ``Ψ ← Ψ + α·r·(Ψ' − Ψ)``, then renormalised to unit length (direction cosines).

    If the update lands on the zero vector (possible only for ``α·r = 1`` with ``Ψ' = −Ψ``
    style coincidences), ``Ψ'`` is returned.
    """
    psi = np.asarray(psi, dtype=np.float64)
    new = psi + alpha * reward * (np.asarray(psi_prime, dtype=np.float64) - psi)
    norm = float(np.linalg.norm(new))
    if norm < 1e-15:
        return np.array(psi_prime, dtype=np.float64)
    return new / norm


def _positive(name: str, value: Any) -> float:
    value = float(value)
    if not math.isfinite(value) or value <= 0:
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return value


class DUDC(Learner):
    """Direct Update on Direction Cosines (Joshi 2003, §5.1), an ask/tell :class:`Learner`.

    Parameters
    ----------
    dim, start, seed, repair : see :class:`~babbler.learners.base.Learner`
    alpha : float > 0, default=0.1
        Learning rate of eq. 5.5 (thesis value).
    delta0 : float > 0, default=0.1·√dim
        Initial step size δ.
    delta_max : float > 0, default=√dim
        Cap of δ under the reversible rule (the box diagonal).
    shrink : float in (0, 1), default=0.5
        δ factor on Good (coarse-to-fine).
    grow : float > 1, default=2.0
        δ factor when the Bad count exceeds ``bad_threshold``.
    bad_threshold : int >= 1, default=30·dim
        Bads since the last Good / restart above which δ grows and EMMP restarts (§5.1.2).
    rewards : (3,) floats, default=(1, 1, -1)
        r of eq. 5.5 for Good, None, Bad.
    maturity_scale : float > 0, default=40
        The 40 of eq. 5.1.
    move : "revert" | "walk" | "silent", default="revert"
        What happens to the current point after an attempt (module docstring).
    direction : "intended" | "executed", default="intended"
        Which Ψ' enters eq. 5.5 when clipping changed the move.
    reset_on_good : bool, default=True
        Reset maturity ι on Good (it is always reset on a restart).
    blocked_is_bad : bool, default=True
        Treat an attempt clipped back onto the current point as Bad.

    Attributes
    ----------
    point : (dim,) current point p;  psi : (dim,) unit Ψ;  delta : float δ;
    iota : int ι;  bads : int Bads since the last Good / restart;  restarts : int.
    """

    name = "dudc"

    def __init__(self, dim: int, start: np.ndarray, seed: int, repair: Repair | None = None, *,
                 alpha: float = 0.1, delta0: float | None = None, delta_max: float | None = None,
                 shrink: float = 0.5, grow: float = 2.0, bad_threshold: int | None = None,
                 rewards: tuple[float, float, float] | list[float] = (1.0, 1.0, -1.0),
                 maturity_scale: float = 40.0, move: str = "revert", direction: str = "intended",
                 reset_on_good: bool = True, blocked_is_bad: bool = True) -> None:
        super().__init__(dim, start, seed, repair)
        root = math.sqrt(self.dim)
        self.alpha = _positive("alpha", alpha)
        self.delta0 = _positive("delta0", 0.1 * root if delta0 is None else delta0)
        self.delta_max = _positive("delta_max", root if delta_max is None else delta_max)
        self.shrink = _positive("shrink", shrink)
        self.grow = _positive("grow", grow)
        if not self.shrink < 1.0 or not self.grow > 1.0:
            raise ValueError(f"need shrink < 1 < grow, got shrink={shrink!r}, grow={grow!r}")
        threshold = 30 * self.dim if bad_threshold is None else bad_threshold
        if not isinstance(threshold, (int, np.integer)) or isinstance(threshold, bool) or threshold < 1:
            raise ValueError(f"bad_threshold must be an integer >= 1, got {bad_threshold!r}")
        self.bad_threshold = int(threshold)
        values = [float(v) for v in rewards]
        if len(values) != 3 or not all(math.isfinite(v) for v in values):
            raise ValueError(f"rewards must be three finite numbers (good, none, bad), got {rewards!r}")
        self.rewards = {"good": values[0], "none": values[1], "bad": values[2]}
        self.maturity_scale = _positive("maturity_scale", maturity_scale)
        if move not in _MOVES:
            raise ValueError(f"move must be one of {_MOVES}, got {move!r}")
        if direction not in _DIRECTIONS:
            raise ValueError(f"direction must be one of {_DIRECTIONS}, got {direction!r}")
        self.move = move
        self.direction = direction
        self.reset_on_good = check_flag("reset_on_good", reset_on_good)
        self.blocked_is_bad = check_flag("blocked_is_bad", blocked_is_bad)

        self._rng = make_rng(self.seed)
        psi = self._rng.standard_normal(self.dim)
        self.psi = psi / np.linalg.norm(psi)
        self.point = self.start.copy()
        self.delta = self.delta0
        self.iota = 0
        self.bads = 0
        self.restarts = 0
        self._returning = False  # next utterance is the revert to ``point``
        self._psi_prime: np.ndarray | None = None

    # -- the ask/tell steps ------------------------------------------------------------------
    def _propose(self) -> np.ndarray:
        if self._returning:
            self._psi_prime = None
            return self.point.copy()
        kappa = maturity(self.iota, self.maturity_scale)  # eq. 5.1
        epsilon = self._rng.uniform(-1.0, 1.0, self.dim)
        self._psi_prime = emmp_direction(self.psi, kappa, epsilon)  # eqs. 5.2–5.4
        return self.point + self.delta * self._psi_prime

    def _feedback(self, x: np.ndarray, label: Label) -> None:
        if self._returning:
            self._returning = False
            self.point = x
            if label == "good":
                self._good()
            return
        psi_prime, self._psi_prime = self._psi_prime, None
        assert psi_prime is not None
        if label is None:  # no reward came: no information; compare the next attempt with p again
            self._returning = self.move == "revert" and not np.array_equal(x, self.point)
            return
        move = x - self.point
        length = float(np.linalg.norm(move))
        blocked = length <= _BLOCKED
        if blocked and self.blocked_is_bad and label != "good":
            label = "bad"
        if self.direction == "executed" and not blocked:
            psi_prime = move / length
        self.psi = update_direction(self.psi, psi_prime, self.alpha, self.rewards[label])  # eq. 5.5
        if label == "good":
            self.point = x
            self._good()
            return
        self.iota += 1
        if label == "none":
            self.point = x
            return
        self.bads += 1
        if self.bads > self.bad_threshold:  # reversible step-size rule (§5.1.2)
            self.delta = min(self.delta * self.grow, self.delta_max)
            self.iota = 0
            self.bads = 0
            self.restarts += 1
        if self.move == "walk":
            self.point = x
        elif self.move == "revert" and not blocked:
            self._returning = True

    def _good(self) -> None:
        """Coarse-to-fine on an absolute Good (§5.1.3): halve δ, reset the Bad count and maturity."""
        self.delta *= self.shrink
        self.bads = 0
        if self.reset_on_good:
            self.iota = 0

    def best(self) -> np.ndarray:
        """The current point ``p`` (the last accepted utterance)."""
        return self.point.copy()

    # -- options and state -------------------------------------------------------------------
    def options(self) -> dict[str, Any]:
        """The constructor's options (the base class's), with ``rewards`` as the list (good, none, bad)."""
        return {**super().options(), "rewards": [self.rewards["good"], self.rewards["none"], self.rewards["bad"]]}

    def _state(self) -> dict[str, Any]:
        return {
            "rng": rng_state(self._rng), "psi": self.psi.copy(), "point": self.point.copy(), "delta": self.delta,
            "iota": self.iota, "bads": self.bads, "restarts": self.restarts, "returning": self._returning,
            "psi_prime": None if self._psi_prime is None else self._psi_prime.copy(),
        }

    def _load_state(self, state: dict[str, Any]) -> None:
        load_rng_state(self._rng, state["rng"])
        self.psi = np.asarray(state["psi"], dtype=np.float64).copy()
        self.point = np.asarray(state["point"], dtype=np.float64).copy()
        self.delta = float(state["delta"])
        self.iota = int(state["iota"])
        self.bads = int(state["bads"])
        self.restarts = int(state["restarts"])
        self._returning = bool(state["returning"])
        psi_prime = state.get("psi_prime")
        self._psi_prime = None if psi_prime is None else np.asarray(psi_prime, dtype=np.float64).copy()

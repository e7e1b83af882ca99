"""What the report plots, as arrays: pure functions over the store's rows.

- :func:`utterances_from_rows` — :meth:`~babbler.store.Store.utterance_history` rows → :class:`Utterances`;
- :func:`convergence_curves` — one :class:`ConvergenceCurve` per vowel (thesis Figs 6.3/6.4);
- :func:`context_paths` — the actions of each context in tick order (Fig. 6.6);
- :func:`final_answers` — the last utterance answering each vowel (the "learned vowel");
- :func:`pb_tokens_from_document` — ``shared/pb_tokens.json`` → :class:`PBTokens` (Fig. 6.1);
- :func:`start_distances`, :func:`measure_action` — the two helpers that need the mouth.

Distances are Euclidean in the unit HL box ``[0, 1]^10``, the synthetic teachers'
convergence measure; the ST-1 convergence level of a vowel is its start distance (the
robot's rest posture to the vowel's target) divided by
:data:`~babbler.teachers.CONVERGENCE_FACTOR` (20, thesis §6.1).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from babbler.acoustics import measure_formants
from babbler.body import Body
from babbler.mouth import VOWEL_KEYS, from_unit, render, repair
from babbler.mouth.peterson_barney import PBTokens, pb_tokens_from_document
from babbler.store.records import ACTION_DIM, REWARD_VALUE
from babbler.teachers import CONVERGENCE_FACTOR

__all__ = [
    "LABEL_SCORES",
    "ConvergenceCurve",
    "ContextPath",
    "PBTokens",
    "Utterances",
    "context_paths",
    "convergence_curves",
    "final_answers",
    "measure_action",
    "pb_tokens_from_document",
    "reward_balance",
    "start_distances",
    "thin",
    "utterances_from_rows",
    "vowel_groups",
]

LABEL_SCORES: dict[str | None, int] = {**REWARD_VALUE, None: 0}
"""What each reward adds to the running balance (None: no reward was applied)."""

MEASURE_SAMPLE_RATE = 11025  # Hz, the body's native rate


@dataclass(frozen=True)
class Utterances:
    """The robot's spoken ticks (silent ones left out), as parallel arrays in tick order.

    Attributes:
        ids: (n,) int64 utterance ids.
        ticks: (n,) int64 tick indices.
        context_ids: (n,) int64 context ids, -1 where the tick had none.
        actions: (n, 10) float64 actions in the unit box.
        targets: (n,) object: the vowel the teacher wanted, or None.
        distances: (n,) float64 distance to the target in the unit HL box, NaN when unknown.
        rewards: (n,) object: the applied, not undone reward label ("good"/"none"/"bad"), or None.
    """

    ids: np.ndarray
    ticks: np.ndarray
    context_ids: np.ndarray
    actions: np.ndarray
    targets: np.ndarray
    distances: np.ndarray
    rewards: np.ndarray

    def __len__(self) -> int:
        return len(self.ids)


def utterances_from_rows(rows: Iterable[Mapping[str, Any]]) -> Utterances:
    """Collect :meth:`~babbler.store.Store.utterance_history` rows (tick order) into :class:`Utterances`.

    Rows without an action (silent or listening ticks) are left out.
    """
    spoken = [row for row in rows if row["action"] is not None]
    return Utterances(
        ids=np.array([row["id"] for row in spoken], dtype=np.int64),
        ticks=np.array([row["tick"] for row in spoken], dtype=np.int64),
        context_ids=np.array([-1 if row["context_id"] is None else row["context_id"] for row in spoken],
                             dtype=np.int64),
        actions=np.array([row["action"] for row in spoken], dtype=np.float64).reshape(len(spoken), ACTION_DIM),
        targets=_objects(row["target"] for row in spoken),
        distances=np.array([np.nan if row["distance"] is None else row["distance"] for row in spoken],
                           dtype=np.float64),
        rewards=_objects(row["reward"] for row in spoken),
    )


def _objects(values: Iterable[Any]) -> np.ndarray:
    items = list(values)
    array = np.empty(len(items), dtype=object)
    array[:] = items
    return array


def _ordered_keys(keys: Iterable[Any], order: Sequence[str]) -> list[Any]:
    """Distinct ``keys`` (None dropped): those in ``order`` first, in that order, then the rest as first met."""
    seen = list(dict.fromkeys(key for key in keys if key is not None))
    return [key for key in order if key in seen] + [key for key in seen if key not in order]


def vowel_groups(utterances: Utterances, *, order: Sequence[str] = VOWEL_KEYS) -> dict[str, np.ndarray]:
    """``{vowel: (m,) indices into utterances}`` for every target met, in tick order.

    Vowels come in ``order`` (default :data:`babbler.mouth.VOWEL_KEYS`), unknown ones after.
    """
    return {
        vowel: np.flatnonzero(utterances.targets == vowel)
        for vowel in _ordered_keys(utterances.targets, order)
    }


def reward_balance(rewards: Sequence[str | None]) -> np.ndarray:
    """(m,) the running balance good − bad after each reward (float64)."""
    return np.cumsum([float(LABEL_SCORES[label]) for label in rewards], dtype=np.float64)


@dataclass(frozen=True)
class ConvergenceCurve:
    """One panel of the convergence figure.

    Attributes:
        key: the vowel, or ``"context N"`` for utterances with no known target.
        vowel: the vowel key, or None.
        indices: (m,) indices into the :class:`Utterances` the curve was made from.
        ticks: (m,) int64.
        values: (m,) float64: distance to the target (``kind == "distance"``) or the running
            reward balance good − bad (``kind == "balance"``, when some distance is unknown,
            as with a human teacher).
        rewards: (m,) object reward labels (or None).
        kind: "distance" or "balance".
        level: the ST-1 convergence level (start distance / 20), or None.
        converged_at: the first tick with ``values <= level``, or None.
    """

    key: str
    vowel: str | None
    indices: np.ndarray
    ticks: np.ndarray
    values: np.ndarray
    rewards: np.ndarray
    kind: Literal["distance", "balance"]
    level: float | None
    converged_at: int | None


def convergence_curves(utterances: Utterances, start: Mapping[str, float]) -> list[ConvergenceCurve]:
    """One :class:`ConvergenceCurve` per vowel answered, then one per context for untargeted utterances.

    Args:
        utterances: the robot's utterances.
        start: ``{vowel: start distance}`` in the unit HL box (see :func:`start_distances`);
            a vowel missing here gets no convergence level.
    """
    groups: list[tuple[str, str | None, np.ndarray]] = [
        (vowel, vowel, indices) for vowel, indices in vowel_groups(utterances).items()
    ]
    untargeted = np.array([target is None for target in utterances.targets], dtype=bool)
    for context_id in np.unique(utterances.context_ids[untargeted]):
        indices = np.flatnonzero(untargeted & (utterances.context_ids == context_id))
        groups.append((f"context {context_id}" if context_id >= 0 else "no context", None, indices))
    curves = []
    for key, vowel, indices in groups:
        distances = utterances.distances[indices]
        rewards = utterances.rewards[indices]
        ticks = utterances.ticks[indices]
        if len(indices) and np.all(np.isfinite(distances)):
            kind: Literal["distance", "balance"] = "distance"
            values = distances
            level = start[vowel] / CONVERGENCE_FACTOR if vowel in start else None
        else:
            kind, values, level = "balance", reward_balance(rewards), None
        reached = np.flatnonzero(values <= level) if level is not None else np.array([], dtype=np.int64)
        converged_at = int(ticks[reached[0]]) if len(reached) else None
        curves.append(ConvergenceCurve(key, vowel, indices, ticks, values, rewards, kind, level, converged_at))
    return curves


@dataclass(frozen=True)
class ContextPath:
    """The actions one context's learner uttered.

    Attributes:
        context_id: the context (-1: utterances logged without one).
        indices: (m,) indices into the :class:`Utterances`, in tick order.
        vowel: the target this context answered most often, or None.
    """

    context_id: int
    indices: np.ndarray
    vowel: str | None


def context_paths(utterances: Utterances) -> list[ContextPath]:
    """One :class:`ContextPath` per context, by context id."""
    paths = []
    for context_id in np.unique(utterances.context_ids):
        indices = np.flatnonzero(utterances.context_ids == context_id)
        counts = Counter(target for target in utterances.targets[indices] if target is not None)
        vowel = counts.most_common(1)[0][0] if counts else None
        paths.append(ContextPath(int(context_id), indices, vowel))
    return paths


def final_answers(utterances: Utterances) -> dict[str, int]:
    """``{vowel: index}`` of the last utterance answering each vowel (the robot's learned vowel)."""
    return {vowel: int(indices[-1]) for vowel, indices in vowel_groups(utterances).items()}


def thin(indices: np.ndarray, max_points: int) -> np.ndarray:
    """At most ``max_points`` (>= 2) of ``indices``, evenly spread, always keeping the first and last."""
    if len(indices) <= max_points:
        return indices
    keep = np.unique(np.round(np.linspace(0, len(indices) - 1, max_points)).astype(np.int64))
    return indices[keep]


def start_distances(vowels: Iterable[str], voice: str) -> dict[str, float]:
    """``{vowel: distance}`` from ``voice``'s rest posture to each vowel's target, in the unit HL box.

    The same start distance the synthetic teachers use; vowels the mouth does not know are left out.
    """
    body = Body(voice)
    return {
        vowel: float(np.linalg.norm(body.target_action(vowel) - body.rest_action))
        for vowel in vowels
        if vowel in VOWEL_KEYS
    }


def measure_action(action: np.ndarray, voice: str, *, seed: int = 0) -> list[float | None]:
    """F1, F2, F3 (Hz, None where not found) of one second of ``voice`` saying ``action`` (10,).

    The utterance is rendered as the robot said it (seed = its utterance id) and measured by
    linear prediction (:func:`babbler.acoustics.measure_formants`). An infeasible action is
    first moved to the nearest feasible one (:func:`babbler.mouth.repair`), as the brain does.
    """
    hl = from_unit(repair(action))
    audio = render(hl, voice, sample_rate=MEASURE_SAMPLE_RATE, duration=1.0, seed=int(seed) % 2**32)
    return measure_formants(audio, MEASURE_SAMPLE_RATE)

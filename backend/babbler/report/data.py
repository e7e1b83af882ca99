"""What the report plots, as arrays: pure functions over the store's rows (and one that listens).

- :func:`utterances_from_rows` — :meth:`~babbler.store.Store.utterance_history` rows → :class:`Utterances`;
- :func:`hear_answers` — how each answer sounds against the vowel the teacher wanted
  (:mod:`babbler.perceived_vowel`): Bark distance, the vowel it is heard as, learned or not;
- :func:`learning_curves` — one :class:`LearningCurve` per vowel (thesis Figs 6.3/6.4);
- :func:`context_paths` — the actions of each context in tick order (Fig. 6.6);
- :func:`final_answers` — the last utterance answering each vowel (the "learned vowel");
- :func:`pb_tokens_from_document` — ``shared/pb_tokens.json`` → :class:`PBTokens` (Fig. 6.1).

"Learned" is the one criterion of :mod:`babbler.perceived_vowel` (``docs/learning.md``, "What
learned means"): an answer is learned when its measured F1-F3 are within
:data:`~babbler.perceived_vowel.LEARNED_BARK` (mean Bark) of the vowel's target in the robot's
voice and it is identified as that vowel.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from babbler.body import Body
from babbler.mouth import VOWEL_KEYS
from babbler.mouth.peterson_barney import PBTokens, pb_tokens_from_document
from babbler.perceived_vowel import HOLD_TICKS, hear
from babbler.store.records import ACTION_DIM, REWARD_VALUE

__all__ = [
    "LABEL_SCORES",
    "MAX_HEARD_PER_VOWEL",
    "ContextPath",
    "Hearings",
    "LearningCurve",
    "PBTokens",
    "Utterances",
    "answers_to_hear",
    "context_paths",
    "final_answers",
    "hear_answers",
    "learning_curves",
    "pb_tokens_from_document",
    "reward_balance",
    "thin",
    "utterances_from_rows",
    "vowel_groups",
]

LABEL_SCORES: dict[str | None, int] = {**REWARD_VALUE, None: 0}
"""What each reward adds to the running balance (None: no reward was applied)."""

MAX_HEARD_PER_VOWEL = 1500
"""At most this many answers per vowel are rendered and heard (each costs a render and an LPC track)."""


@dataclass(frozen=True)
class Utterances:
    """The robot's spoken ticks (silent ones left out), as parallel arrays in tick order.

    Attributes
    ----------
    ids : ndarray, shape (n,), int64
        Utterance row ids in the store.
    seeds : ndarray, shape (n,), int64
        The brain's utterance ids, the seeds their audio was rendered with: the k-th spoken tick of
        the robot is utterance k (:class:`~babbler.brain.brain.Brain` counts from 1 and only when it
        speaks), so the history must start at the robot's first tick.
    ticks : ndarray, shape (n,), int64
        Tick indices.
    context_ids : ndarray, shape (n,), int64
        Context ids, -1 where the tick had none.
    actions : ndarray, shape (n, 10), float64
        Actions in the unit box.
    targets : ndarray, shape (n,), object
        The vowel the teacher wanted (a synthetic teacher's vowel, a human teacher's vowel tag), or None.
    distances : ndarray, shape (n,), float64
        The teacher's own distance to the target as logged (unit HL box), NaN when unknown.
    rewards : ndarray, shape (n,), object
        The applied, not undone reward label ("good"/"none"/"bad"), or None.
    """

    ids: np.ndarray
    seeds: np.ndarray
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
        seeds=np.arange(1, len(spoken) + 1, dtype=np.int64),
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


def answers_to_hear(ticks: np.ndarray, max_count: int, recent_after: int) -> np.ndarray:
    """Which of one vowel's answers to hear: every one after tick ``recent_after``, an even spread of the rest.

    Parameters
    ----------
    ticks : ndarray, shape (m,), int
        The answers' ticks, ascending.
    max_count : int >= 1
        At most this many positions in all; the newest answers come first when they alone exceed it.
    recent_after : int
        Answers at later ticks are all kept (the window the "now" of the summary is taken over).

    Returns
    -------
    ndarray, shape (k,), int64
        Ascending positions into ``ticks``, ``k <= max_count``; the first answer is kept when the budget
        leaves room for older answers.
    """
    count = len(ticks)
    recent = min(int(np.count_nonzero(np.asarray(ticks) > recent_after)), max_count)
    older, budget = count - recent, max_count - recent
    if older <= budget:
        kept_older = np.arange(older)
    elif budget <= 0:
        kept_older = np.zeros(0, dtype=np.int64)
    else:
        kept_older = np.unique(np.round(np.linspace(0, older - 1, budget)).astype(np.int64))
    return np.concatenate([kept_older, np.arange(older, count)]).astype(np.int64)


@dataclass(frozen=True)
class Hearings:
    """How the answers sound against the vowel the teacher wanted, parallel to :class:`Utterances` (n,).

    Attributes
    ----------
    heard : ndarray, shape (n,), bool
        Rendered and heard: the utterance has a target the mouth knows and was not thinned out.
    bark : ndarray, shape (n,), float64
        Mean Bark over F1-F3 to the target in the robot's voice; ``inf`` when nothing vowel-like
        was heard (silence), NaN when not heard.
    heard_as : ndarray, shape (n,), object
        The vowel key it is identified as, or None (silent or not heard).
    learned : ndarray, shape (n,), bool
        Within :data:`~babbler.perceived_vowel.LEARNED_BARK` of the target and identified as it.
    formants : ndarray, shape (n, 3), float64
        Measured F1-F3 (Hz); NaN where silent or not heard.
    recent_after : int
        Every answer after this tick was heard (none thinned out).
    """

    heard: np.ndarray
    bark: np.ndarray
    heard_as: np.ndarray
    learned: np.ndarray
    formants: np.ndarray
    recent_after: int


def hear_answers(
    utterances: Utterances,
    voice: str,
    *,
    last_tick: int | None = None,
    max_per_vowel: int = MAX_HEARD_PER_VOWEL,
    recent_ticks: int = HOLD_TICKS,
) -> Hearings:
    """Render each answer as the robot said it and hear it against its target (:func:`~babbler.perceived_vowel.hear`).

    Each action is rendered by ``Body(voice).utter(action, seed)`` with the utterance's seed
    (:attr:`Utterances.seeds`), so the audio is the one the teacher heard. Utterances without a
    target, or with one the mouth does not know, are not heard. Per vowel at most
    ``max_per_vowel`` answers are heard (:func:`answers_to_hear`): all those of the last
    ``recent_ticks`` ticks up to ``last_tick`` (default: the last utterance's), an even spread of
    the older ones. Cost: one render and one LPC track per answer heard.
    """
    count = len(utterances)
    heard = np.zeros(count, dtype=bool)
    bark = np.full(count, np.nan)
    heard_as = _objects([None] * count)
    learned = np.zeros(count, dtype=bool)
    formants = np.full((count, 3), np.nan)
    if last_tick is None:
        last_tick = int(utterances.ticks.max()) if count else 0
    recent_after = int(last_tick) - recent_ticks
    body = Body(voice)
    for vowel, indices in vowel_groups(utterances).items():
        if vowel not in VOWEL_KEYS:
            continue
        for index in indices[answers_to_hear(utterances.ticks[indices], max_per_vowel, recent_after)]:
            audio = body.utter(utterances.actions[index], seed=int(utterances.seeds[index]))
            hearing = hear(audio, body.sample_rate, voice, (vowel,))
            distance = hearing.distance_to(vowel)
            heard[index] = True
            bark[index] = np.inf if distance is None else distance
            heard_as[index] = hearing.heard_as
            learned[index] = hearing.learned(vowel)
            if hearing.formants is not None:
                formants[index] = hearing.formants
    return Hearings(heard, bark, heard_as, learned, formants, recent_after)


@dataclass(frozen=True)
class LearningCurve:
    """One panel of the learning figure: a vowel's answers as heard, or a reward balance.

    Attributes
    ----------
    key : str
        The vowel, or ``"context N"`` for utterances with no known target.
    vowel : str or None
        The vowel key, or None.
    indices : ndarray, shape (m,), int64
        Indices into the :class:`Utterances` drawn (for ``"bark"``: the answers heard).
    ticks : ndarray, shape (m,), int64
    values : ndarray, shape (m,), float64
        ``kind == "bark"``: Bark to the target (``inf``: silent); ``kind == "balance"`` (no target, or
        none heard): the running reward balance good − bad.
    rewards : ndarray, shape (m,), object
        Reward labels (or None).
    kind : {"bark", "balance"}
    answers : int
        Utterances in the group, heard or not (``answers >= m``).
    learned : ndarray, shape (m,), bool
        Which answers were learned (all False for a balance).
    heard_as : ndarray, shape (m,), object
        The vowel each answer is identified as, or None.
    learned_at : int or None
        The tick of the first learned answer heard.
    recent_bark : float or None
        Median Bark of the answers after :attr:`Hearings.recent_after` (the last one if none); ``inf``
        when most were silent.
    heard_now : str or None
        What the last answer is heard as (None: silent, or a balance).
    """

    key: str
    vowel: str | None
    indices: np.ndarray
    ticks: np.ndarray
    values: np.ndarray
    rewards: np.ndarray
    kind: Literal["bark", "balance"]
    answers: int
    learned: np.ndarray
    heard_as: np.ndarray
    learned_at: int | None
    recent_bark: float | None
    heard_now: str | None


def learning_curves(utterances: Utterances, hearings: Hearings) -> list[LearningCurve]:
    """One :class:`LearningCurve` per vowel answered, then one per context for untargeted utterances.

    Parameters
    ----------
    utterances : Utterances
        The robot's utterances.
    hearings : Hearings
        :func:`hear_answers` of ``utterances``; a vowel none of whose answers was heard gets a balance.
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
        heard = indices[hearings.heard[indices]]
        if vowel is None or len(heard) == 0:
            curves.append(LearningCurve(
                key, vowel, indices, utterances.ticks[indices], reward_balance(utterances.rewards[indices]),
                utterances.rewards[indices], "balance", len(indices), np.zeros(len(indices), dtype=bool),
                _objects([None] * len(indices)), None, None, None))
            continue
        ticks, values, learned = utterances.ticks[heard], hearings.bark[heard], hearings.learned[heard]
        recent = ticks > hearings.recent_after
        recent[-1] = True
        first = np.flatnonzero(learned)
        curves.append(LearningCurve(
            key, vowel, heard, ticks, values, utterances.rewards[heard], "bark", len(indices), learned,
            hearings.heard_as[heard], int(ticks[first[0]]) if len(first) else None,
            float(np.median(values[recent])), hearings.heard_as[heard[-1]]))
    return curves


@dataclass(frozen=True)
class ContextPath:
    """The actions one context's learner uttered.

    Attributes
    ----------
    context_id : int
        The context (-1: utterances logged without one).
    indices : ndarray, shape (m,), int64
        Indices into the :class:`Utterances`, in tick order.
    vowel : str or None
        The target this context answered most often.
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

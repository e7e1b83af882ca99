"""``babbler report``: one self-contained HTML page about what a robot learned.

The page follows chapter 6 of Joshi (2003):

1. how each answer to each vowel sounds, and when the vowel was learned (thesis Figs 6.3/6.4;
   "learned" as :mod:`babbler.perceived_vowel` defines it) — :func:`figures.learning_figure`;
2. the trajectory of the actions in their first two principal components (Fig. 6.6) —
   :func:`figures.pca_figure`;
3. the final answers on the F1–F2 chart over Peterson & Barney's speakers (Fig. 6.1) —
   :func:`figures.formant_figure`.

Modules: :mod:`.data` (store rows → arrays, pure), :mod:`.pca`, :mod:`.figures` (one function
per figure), :mod:`.template` (the HTML page). This module reads the store and puts them together:
:func:`collect_report` → :func:`build_report` → :func:`write_report`.
"""

from __future__ import annotations

import json
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import plotly.io as pio

from babbler.acoustics import measure_formants
from babbler.body import Body
from babbler.errors import NotFound
from babbler.mouth import VOICE_NAMES, VOWEL_KEYS, get_vowel
from babbler.mouth.peterson_barney import PB_TOKENS_JSON
from babbler.perceived_vowel import HOLD_TICKS, LEARNED_BARK, reference_formants
from babbler.report import figures
from babbler.report.data import (
    MAX_HEARD_PER_VOWEL,
    ContextPath,
    Hearings,
    LearningCurve,
    PBTokens,
    Utterances,
    context_paths,
    final_answers,
    hear_answers,
    learning_curves,
    pb_tokens_from_document,
    utterances_from_rows,
)
from babbler.report.figures import FIGURE_IDS, LearnedPoint
from babbler.report.pca import PCA, fit_pca
from babbler.report.template import Section, Table, render_page
from babbler.store import Store
from babbler.store.records import Robot, Session

__all__ = ["FIGURE_IDS", "NothingToReport", "ReportData", "build_report", "collect_report", "write_report"]

PLOTLY_CONFIG = {"displaylogo": False, "responsive": True, "toImageButtonOptions": {"format": "png", "scale": 2}}


class NothingToReport(NotFound, ValueError):
    """The robot exists but there is nothing to plot yet (no utterance), or it cannot be plotted."""


@dataclass(frozen=True)
class ReportData:
    """Everything the page shows, read from the store.

    Attributes
    ----------
    robot : Robot
    sessions : list of Session
        The robot's teaching sessions.
    logged_ticks : int
        Ticks in the log (silent ones included).
    utterances : Utterances
        The spoken ticks.
    hearings : Hearings
        How the answers sound against the vowels the teacher wanted.
    vowels : tuple of str
        The vowels taught (targets met or listed in a session's config), in
        :data:`babbler.mouth.VOWEL_KEYS` order, unknown ones after.
    curves : list of LearningCurve
        One per vowel (or per context without a target).
    paths : list of ContextPath
        The actions of each context.
    pca : PCA
        The 2-D PCA of all uttered actions (unit box).
    targets : dict of str to ndarray, shape (10,)
        Unit-box targets for the robot's voice.
    rest : ndarray, shape (10,)
        The robot's rest posture.
    best : dict of int to ndarray, shape (10,)
        The learners' best actions at the newest checkpoint, per context id.
    checkpoint_tick : int or None
        The tick of that checkpoint.
    learned : list of LearnedPoint
        The final answers on the formant chart.
    pb : PBTokens
        Peterson & Barney's tokens.
    notes : list of str
        Warnings for the reader.
    """

    robot: Robot
    sessions: list[Session]
    logged_ticks: int
    utterances: Utterances
    hearings: Hearings
    vowels: tuple[str, ...]
    curves: list[LearningCurve]
    paths: list[ContextPath]
    pca: PCA
    targets: dict[str, np.ndarray]
    rest: np.ndarray
    best: dict[int, np.ndarray]
    checkpoint_tick: int | None
    learned: list[LearnedPoint]
    pb: PBTokens
    notes: list[str]


def collect_report(store: Store, robot_id: int, *, pb_tokens: Path = PB_TOKENS_JSON) -> ReportData:
    """Read what the report shows about robot ``robot_id``, and hear its answers (:func:`.data.hear_answers`).

    Raises
    ------
    NotFoundError
        The robot does not exist.
    NothingToReport
        It has not uttered anything yet, or has a voice the mouth does not know.
    """
    robot = store.get_robot(robot_id)
    if robot.voice not in VOICE_NAMES:
        raise NothingToReport(f"robot {robot_id} has the voice {robot.voice!r}; voices are {', '.join(VOICE_NAMES)}")
    sessions = store.list_sessions(robot_id)
    rows = store.utterance_history(robot_id)
    utterances = utterances_from_rows(rows)
    if len(utterances) == 0:
        raise NothingToReport(f"robot {robot_id} has not uttered anything yet ({len(rows)} silent ticks logged)")
    vowels = _taught_vowels(utterances, sessions)
    known = [v for v in vowels if v in VOWEL_KEYS]
    body = Body(robot.voice)
    hearings = hear_answers(utterances, robot.voice, last_tick=int(rows[-1]["tick"]))
    targets = {v: body.target_action(v) for v in known}
    best, checkpoint_tick, notes = _best_actions(store, robot_id)
    learned = []
    finals = final_answers(utterances)
    for vowel in vowels:
        if vowel not in finals:
            continue
        index = finals[vowel]
        if hearings.heard[index]:
            f1, f2 = (None if np.isnan(f) else float(f) for f in hearings.formants[index, :2])
        else:  # a vowel the mouth has no target for: measured, but not judged
            f1, f2, _ = measure_formants(body.utter(utterances.actions[index], seed=int(utterances.seeds[index])),
                                         body.sample_rate)
        target = target_measured = None
        if vowel in targets:
            nominal = get_vowel(vowel).targets[robot.voice]
            target = (nominal["f1"], nominal["f2"])
            target_measured = reference_formants(vowel, robot.voice)[:2]
        learned.append(LearnedPoint(vowel, (f1, f2) if f1 is not None and f2 is not None else None, target,
                                    target_measured, int(utterances.ticks[index])))
        if f1 is None or f2 is None:
            notes.append(f"The final answer to {figures.vowel_label(vowel)} is silent: no formants were heard.")
    with pb_tokens.open(encoding="utf-8") as handle:
        pb = pb_tokens_from_document(json.load(handle))
    return ReportData(
        robot=robot, sessions=sessions, logged_ticks=len(rows), utterances=utterances, hearings=hearings,
        vowels=vowels, curves=learning_curves(utterances, hearings), paths=context_paths(utterances), pca=fit_pca(utterances.actions, n_components=2),
        targets=targets, rest=np.array(body.rest_action), best=best, checkpoint_tick=checkpoint_tick,
        learned=learned, pb=pb, notes=notes,
    )


def _taught_vowels(utterances: Utterances, sessions: Sequence[Session]) -> tuple[str, ...]:
    listed: list[str] = []
    for session in sessions:
        configured = session.config.get("vowels") if isinstance(session.config, dict) else None
        if isinstance(configured, list):
            listed += [v for v in configured if isinstance(v, str)]
    met = [t for t in utterances.targets if t is not None]
    distinct = list(dict.fromkeys(met + listed))
    return tuple([v for v in VOWEL_KEYS if v in distinct] + [v for v in distinct if v not in VOWEL_KEYS])


def _best_actions(store: Store, robot_id: int) -> tuple[dict[int, np.ndarray], int | None, list[str]]:
    """The learners' best actions at the newest checkpoint; no checkpoint (or an unreadable one) gives none."""
    from babbler.brain.brain import Brain

    checkpoint = store.latest_checkpoint(robot_id)
    if checkpoint is None:
        return {}, None, []
    try:
        brain = Brain.from_state_dict(checkpoint.brain_tree["brain"])
        best = {cid: np.asarray(brain.best_action(cid), dtype=np.float64) for cid in sorted(brain.learners)}
    except (AttributeError, IndexError, KeyError, TypeError, ValueError) as error:  # a tree from another build
        note = f"The newest checkpoint (tick {checkpoint.tick}) could not be read, so the learners' best " \
               f"actions are not shown: {error}"
        return {}, checkpoint.tick, [note]
    return best, checkpoint.tick, []


def build_report(store: Store, robot_id: int) -> str:
    """The report page of robot ``robot_id`` as one HTML document (plotly.js inline; no network needed).

    Raises
    ------
    NotFoundError
        The robot does not exist.
    NothingToReport
        It has not uttered anything yet.
    """
    return render_report(collect_report(store, robot_id))


def write_report(store: Store, robot_id: int, path: str | Path) -> Path:
    """Write :func:`build_report`'s page to ``path`` (UTF-8; parent folders created); returns the path."""
    page = build_report(store, robot_id)
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(page, encoding="utf-8")
    return target


def render_report(data: ReportData) -> str:
    """The HTML page for already collected :class:`ReportData`."""
    learning = figures.learning_figure(data.curves, data.utterances)
    trajectory = figures.pca_figure(data.utterances, data.paths, data.pca, targets=data.targets, rest=data.rest,
                                    best=data.best, bark=data.hearings.bark)
    formants = figures.formant_figure(data.pb, data.learned, voice=data.robot.voice)
    divs = [
        pio.to_html(figure, include_plotlyjs=number == 0, full_html=False, div_id=figure_id, config=PLOTLY_CONFIG)
        for number, (figure_id, figure) in enumerate(zip(FIGURE_IDS, (learning, trajectory, formants)))
    ]
    robot = data.robot
    sections = [
        Section(FIGURE_IDS[0], "Learning per vowel, by how the answers sound (thesis Figs 6.3, 6.4)", divs[0],
                _learning_caption(data)),
        Section(FIGURE_IDS[1], "Trajectory of the actions (thesis Fig. 6.6)", divs[1], _trajectory_caption(data)),
        Section(FIGURE_IDS[2], "Final answers on the formant chart (thesis Fig. 6.1)", divs[2],
                _formant_caption(data)),
    ]
    return render_page(
        title=f"Babbler report: robot {robot.id} “{robot.name}”",
        lede=f"What the robot learned from its teachers, generated {time.strftime('%Y-%m-%d %H:%M')}. "
             "The figures are interactive: hover for values, drag to zoom, double-click to zoom out, "
             "click a legend entry to hide or show it.",
        facts=_facts(data),
        summary=_summary(data),
        sections=sections,
        notes=data.notes,
        footer="Self-contained page: plotly.js is embedded, nothing is loaded from the network. "
               "After Joshi, A. (2003), M.S. thesis, Michigan State University, chapter 6.",
    )


def _facts(data: ReportData) -> list[tuple[str, str]]:
    robot = data.robot
    sessions = "; ".join(
        f"#{s.id} {s.teacher}" + (f" ({', '.join(map(str, s.config['vowels']))})"
                                  if isinstance(s.config.get("vowels"), list) else "")
        for s in data.sessions
    ) or "none"
    contexts = len({p.context_id for p in data.paths if p.context_id >= 0})
    return [
        ("id", str(robot.id)),
        ("name", robot.name),
        ("learner", robot.learner),
        ("voice", robot.voice),
        ("ticks", f"{robot.ticks} lived; {data.logged_ticks} logged, {len(data.utterances)} with an utterance"),
        ("contexts", f"{robot.contexts} known; {contexts} answered"),
        ("created", time.strftime("%Y-%m-%d %H:%M", time.localtime(robot.created_at))),
        ("sessions", sessions),
        ("vowels taught", ", ".join(figures.vowel_label(v) for v in data.vowels) or "none named"),
    ]


def _summary(data: ReportData) -> Table | None:
    finals = {point.vowel: point for point in data.learned}
    rows = []
    for curve in data.curves:
        if curve.vowel is None:
            continue
        point = finals.get(curve.vowel)
        rows.append([
            figures.vowel_label(curve.vowel),
            str(curve.answers),
            "–" if curve.learned_at is None else str(curve.learned_at),
            _now(curve, data.hearings.recent_after),
            _pair(point.learned if point else None),
            _target(point),
        ])
    if not rows:
        return None
    headers = ("vowel", "answers", "learned at tick", "now", "last answer F1, F2 (Hz)", "target F1, F2 (Hz)")
    return Table(headers, rows)


def _now(curve: LearningCurve, recent_after: int) -> str:
    """Median Bark of the recent answers, then the last one's Bark and what it is heard as."""
    if curve.kind != "bark" or curve.recent_bark is None:
        return "–"
    recent = max(int(np.count_nonzero(curve.ticks > recent_after)), 1)
    median = "silent" if np.isinf(curve.recent_bark) else f"{curve.recent_bark:.2f} Bark"
    last = "silent" if curve.heard_now is None else \
        f"{curve.values[-1]:.2f} Bark, heard as {figures.vowel_label(curve.heard_now)}"
    return f"{median} (median of the last {recent}); last answer {last}"


def _pair(values: tuple[float, float] | None) -> str:
    return "–" if values is None else f"{values[0]:.0f}, {values[1]:.0f}"


def _target(point: LearnedPoint | None) -> str:
    if point is None or point.target is None:
        return "–"
    said = f" (said {_pair(point.target_measured)})" if point.target_measured is not None else ""
    return _pair(point.target) + said


def _learning_caption(data: ReportData) -> list[str]:
    group = {"man": "men", "woman": "women", "child": "children"}[data.robot.voice]
    paragraphs = [
        "Each panel follows one vowel the teacher asked for. Every marker is one answer of the robot, rendered "
        "again as the robot said it and heard the way babbler train and the teaching page hear it: F1–F3 "
        "measured by linear prediction; the distance is the mean over F1–F3 of the difference in Bark (one Bark "
        "is about one critical band of hearing) to the vowel's target spoken by the same mouth; and the answer "
        f"is identified as the most likely vowel among Peterson & Barney's (1952) {group}. "
        f"An answer is learned when it is within {LEARNED_BARK:g} Bark (dashed line) and heard as the vowel "
        "(docs/learning.md, section “What learned means”): learned answers are filled markers, the others open. "
        "Shape and colour give the reward (▲ Good, ■ None, ▼ Bad, ● no reward applied). Crosses on the "
        f"{figures.BARK_CAP:g}-Bark line are silent answers (nothing vowel-like was heard); answers farther than "
        f"{figures.BARK_CAP:g} Bark are drawn on that line too. A panel's title gives the tick of the first "
        f"learned answer; the summary's “now” is the median over the answers of the last {HOLD_TICKS} ticks, "
        "the window babbler train holds a vowel over.",
    ]
    thinned = [curve for curve in data.curves if curve.kind == "bark" and len(curve.ticks) < curve.answers]
    if thinned:
        counts = ", ".join(f"{len(c.ticks)} of the {c.answers} answers to {figures.vowel_label(c.vowel)}"
                           for c in thinned)
        paragraphs.append(
            f"Hearing costs a render and a formant track per answer, so at most {MAX_HEARD_PER_VOWEL} answers per "
            f"vowel are heard: every answer of the last {HOLD_TICKS} ticks and an even spread of the older ones. "
            f"Heard here: {counts}. “Learned at tick” is then the first learned answer among those heard; "
            "the true first may be a little earlier.")
    if any(curve.kind == "balance" for curve in data.curves):
        paragraphs.append(
            "Panels without a vowel to hear the answers against (a human teacher who did not tag the vowel it "
            "wanted) show the running balance of rewards instead, Good minus Bad: the curve rises while the "
            "teacher is pleased.")
    return paragraphs


def _trajectory_caption(data: ReportData) -> list[str]:
    ratio = data.pca.explained_ratio
    paragraphs = [
        f"Every action the robot uttered is a point of the ten-dimensional unit box; this plane is spanned by "
        f"the two directions along which its {len(data.utterances)} actions varied most (principal components; "
        f"together {100 * (ratio[0] + ratio[1]):.0f} % of the variance; the axis titles give the largest "
        f"loadings). Each context (a situation the robot recognises, such as one teacher prompt) has its own "
        f"learner: its answers are joined in time order and fade from pale (old) to solid (new); the large ringed "
        f"dot is its last answer. Stars are the vowels' targets for a {data.robot.voice}'s voice projected into the "
        f"same plane; the black square is the voice's rest posture, where every learner starts. Points that are close here may still differ in the eight hidden "
        f"dimensions (compare Joshi 2003, Fig. 6.6, right).",
    ]
    if data.best:
        paragraphs.append(
            f"Open diamonds: the action each context's learner currently considers best, read from the newest "
            f"checkpoint (tick {data.checkpoint_tick}).")
    return paragraphs


def _formant_caption(data: ReportData) -> list[str]:
    voice = data.robot.voice
    group = {"man": "men", "woman": "women", "child": "children"}[voice]
    return [
        "The classic vowel chart: the second formant F2 runs along the top and decreases to the right, the first "
        "formant F1 runs down the right-hand side and increases downwards, so front vowels sit left, back vowels "
        "right, close vowels at the top and open vowels at the bottom, roughly where the tongue is.",
        f"Small dots are the single tokens of Peterson & Barney's (1952) {group}: coloured for the vowels taught, "
        f"grey for the others (the other speaker groups can be switched on in the legend). Open "
        f"circles are the targets (the PB means for a {voice}, shared/vowels.json). Large dots are the robot's "
        f"final answer to each vowel, synthesised again and measured by linear prediction (LPC), with an arrow "
        f"to its target; whether it counts as learned is in the summary and the first figure. Crosses are the targets themselves spoken by the robot's mouth and "
        f"measured the same way: the gap between a cross and its circle is the synthesiser's and the "
        f"measurement's own bias, not a learning error.",
    ]

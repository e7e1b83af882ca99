"""The report's three figures, one function each, returning :class:`plotly.graph_objects.Figure`.

- :func:`learning_figure` — how far each answer sounds from its vowel (Bark) against tick, one
  panel per vowel (thesis Figs 6.3/6.4), or the running reward balance where no vowel was named;
- :func:`pca_figure` — the actions of each context in the plane of their first two
  principal components (Fig. 6.6, right);
- :func:`formant_figure` — the learned vowels on the F1–F2 chart over Peterson & Barney's
  speakers (Fig. 6.1), in the phonetic orientation.

Styling is shared: large type, black axes, the colour-blind-safe Okabe–Ito palette, one
colour per vowel across figures.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import plotly.graph_objects as go
from plotly.subplots import make_subplots

from babbler.mouth import CONTROL_NAMES, VOWEL_KEYS, get_vowel
from babbler.perceived_vowel import LEARNED_BARK
from babbler.report.data import ContextPath, LearningCurve, PBTokens, Utterances, thin
from babbler.report.pca import PCA

__all__ = [
    "FIGURE_IDS",
    "LearnedPoint",
    "describe_component",
    "formant_figure",
    "learning_figure",
    "pca_figure",
    "vowel_color",
    "vowel_label",
]

FIGURE_IDS = ("learning", "trajectory", "formants")
"""The HTML ids of the three figures' divs, in page order."""

FONT = {"family": "DejaVu Sans, Helvetica, Arial, sans-serif", "size": 18, "color": "#111111"}
VOWEL_COLORS = {
    "a": "#0072B2", "e": "#E69F00", "i": "#009E73", "ae": "#CC79A7", "u": "#D55E00", "iy": "#56B4E9", "uw": "#7A4A1F",
}
_OTHER_COLORS = ("#332288", "#117733", "#882255", "#44AA99", "#999933", "#AA4499", "#6699CC", "#661100")
REWARD_STYLES = {  # label -> (legend text, colour, marker symbol; its "-open" variant marks an answer not learned)
    "good": ("Good", "#009E73", "triangle-up"),
    "none": ("None", "#7F7F7F", "square"),
    "bad": ("Bad", "#D55E00", "triangle-down"),
    None: ("no reward", "#111111", "circle"),
}
BARK_CAP = 4.0  # Bark; farther answers, and silent ones, are drawn on this line (categories lie 1.5-4 Bark apart)
LEVEL_NAME = f"learned: within {LEARNED_BARK:g} Bark and heard as the vowel"
MAX_POINTS = 3000  # per panel or context; longer histories are thinned evenly for the browser
_AXIS = {"showline": True, "linecolor": "#111111", "linewidth": 1.5, "mirror": True, "ticks": "outside",
         "gridcolor": "#D9D9D9", "zeroline": False, "title": {"font": {"size": 18}}}
_PATH_SYMBOLS = ("circle", "diamond", "square", "triangle-up", "pentagon")


def vowel_label(key: str | None) -> str:
    """``"/ɑ/ car"`` for a known vowel key, the key itself otherwise."""
    if key is None:
        return "no target"
    try:
        vowel = get_vowel(key)
    except ValueError:
        return key
    return f"/{vowel.ipa}/ {vowel.keyword}"


def vowel_color(key: str | None, fallback: int = 0) -> str:
    """The vowel's colour, or the ``fallback``-th of a second palette for unknown vowels and contexts."""
    if key in VOWEL_COLORS:
        return VOWEL_COLORS[key]
    return _OTHER_COLORS[fallback % len(_OTHER_COLORS)]


def _ipa(key: str) -> str:
    try:
        return f"/{get_vowel(key).ipa}/"
    except ValueError:
        return key


def _style(figure: go.Figure, title: str, height: int) -> go.Figure:
    figure.update_layout(
        title={"text": title, "x": 0.0, "xanchor": "left", "font": {"size": 24}},
        template="plotly_white",
        font=FONT,
        height=height,
        margin={"l": 90, "r": 40, "t": 130, "b": 80},
        legend={"font": {"size": 16}, "bordercolor": "#111111", "borderwidth": 1, "bgcolor": "rgba(255,255,255,0.9)"},
        hoverlabel={"font": {"size": 16}},
        paper_bgcolor="white",
        plot_bgcolor="white",
    )
    figure.update_xaxes(**_AXIS)
    figure.update_yaxes(**_AXIS)
    return figure


# ---------------------------------------------------------------- Fig 6.3 / 6.4


def learning_figure(
    curves: Sequence[LearningCurve], utterances: Utterances, *, max_points: int = MAX_POINTS
) -> go.Figure:
    """How far each answer sounds from its vowel (Bark, linear axis) against tick, one panel per curve.

    Markers are coloured and shaped by the reward the answer got, filled when the answer was
    learned and open when not; silent answers (nothing vowel-like heard) are crosses on the
    :data:`BARK_CAP` line, as are answers farther than it. The dashed line is the learned level,
    :data:`~babbler.perceived_vowel.LEARNED_BARK`. A ``"balance"`` curve (no vowel named) shows the
    running reward balance good − bad instead.
    """
    count = max(len(curves), 1)
    cols = 1 if count == 1 else 2 if count <= 4 else 3
    rows = math.ceil(count / cols)
    titles = [_curve_title(curve) for curve in curves]
    figure = make_subplots(rows=rows, cols=cols, subplot_titles=titles or None,
                           horizontal_spacing=0.08 if cols > 1 else 0.0, vertical_spacing=min(0.3 / rows, 0.12))
    legend_seen: set[object] = set()
    for number, curve in enumerate(curves):
        row, col = number // cols + 1, number % cols + 1
        shown = thin(np.arange(len(curve.ticks)), max_points)
        ticks = curve.ticks[shown]
        drawn = np.minimum(curve.values[shown], BARK_CAP) if curve.kind == "bark" else curve.values[shown]
        figure.add_trace(go.Scatter(x=ticks, y=drawn, mode="lines", line={"color": "#555555", "width": 1.5},
                                    hoverinfo="skip", showlegend=False), row=row, col=col)
        for trace in _answer_markers(curve, shown, drawn, utterances):
            trace.showlegend = trace.legendgroup not in legend_seen
            legend_seen.add(trace.legendgroup)
            figure.add_trace(trace, row=row, col=col)
        if curve.kind == "bark" and len(curve.ticks):
            figure.add_trace(go.Scatter(
                x=[int(curve.ticks[0]), int(curve.ticks[-1])], y=[LEARNED_BARK, LEARNED_BARK], mode="lines",
                name=LEVEL_NAME, legendgroup="level", showlegend="level" not in legend_seen,
                line={"color": "#111111", "width": 2.5, "dash": "dash"}, hovertemplate=f"{LEVEL_NAME}<extra></extra>",
            ), row=row, col=col)
            legend_seen.add("level")
        # Axis titles on the first column only: beside the others they would run into the neighbour panel.
        if curve.kind == "bark":
            figure.update_yaxes(range=[0.0, 1.05 * BARK_CAP], dtick=1,
                                title={"text": "Bark to the vowel" if col == 1 else ""}, row=row, col=col)
        else:
            figure.update_yaxes(title={"text": "reward balance (good − bad)" if col == 1 else ""}, row=row, col=col)
        figure.update_xaxes(title={"text": "tick"}, row=row, col=col)
    top, bottom = 190, 80
    height = top + bottom + 380 * rows
    kinds = {curve.kind for curve in curves}
    if kinds == {"balance"}:
        title = "Learning: running reward balance (no vowel was named to hear the answers against)"
    elif kinds == {"bark"} or not kinds:
        title = "Learning per vowel: how far each answer sounds from the vowel (Bark)"
    else:
        title = "Learning per vowel: Bark to the vowel, or the reward balance where no vowel was named"
    _style(figure, title, height)
    figure.update_annotations(font={"size": 20})
    # Title at the very top, then the legend, then the panels' own titles just above the plot area.
    figure.update_layout(
        title={"yref": "container", "y": 1.0, "yanchor": "top", "pad": {"t": 16}},
        legend={"orientation": "h", "x": 0.0, "xanchor": "left", "y": 1.0 + 62 / (height - top - bottom),
                "yanchor": "bottom"},
        margin={"t": top, "b": bottom},
    )
    return figure


def _answer_markers(curve: LearningCurve, shown: np.ndarray, drawn: np.ndarray,
                    utterances: Utterances) -> list[go.Scatter]:
    """One marker trace per (reward, state) present; states are learned / not learned / silent (bark only)."""
    indices, rewards = curve.indices[shown], curve.rewards[shown]
    values, learned, heard_as = curve.values[shown], curve.learned[shown], curve.heard_as[shown]
    if curve.kind == "bark":
        silent = ~np.isfinite(values)
        states = {"learned": learned & ~silent, "not learned": ~learned & ~silent, "silent": silent}
        measures = [
            "silent (nothing vowel-like heard)" if not np.isfinite(v) else
            f"{v:.2f} Bark, heard as {_ipa(h) if h else '–'}" + (" (learned)" if ok else "")
            for v, h, ok in zip(values, heard_as, learned)
        ]
    else:
        states = {"": np.ones(len(shown), dtype=bool)}
        measures = [f"balance {v:+.0f}" for v in values]
    traces = []
    for label, (text, color, symbol) in REWARD_STYLES.items():
        of_label = np.array([reward == label for reward in rewards], dtype=bool)
        for state, mask in states.items():
            chosen = np.flatnonzero(of_label & mask)
            if not len(chosen):
                continue
            marker_symbol = {"not learned": f"{symbol}-open", "silent": "x"}.get(state, symbol)
            name = f"{text}, {state}" if state else text
            traces.append(go.Scatter(
                x=curve.ticks[shown][chosen], y=drawn[chosen], mode="markers", name=name,
                legendgroup=f"reward-{name}",
                marker={"color": color, "symbol": marker_symbol, "size": 10 if state == "silent" else 9,
                        "line": {"color": color, "width": 1.5}},
                customdata=[[measures[i], int(utterances.context_ids[indices[i]]), int(utterances.ids[indices[i]])]
                            for i in chosen],
                hovertemplate=f"tick %{{x}}<br>%{{customdata[0]}}<br>reward {text}"
                              "<br>context %{customdata[1]}<br>utterance %{customdata[2]}<extra></extra>",
            ))
    return traces


def _curve_title(curve: LearningCurve) -> str:
    name = vowel_label(curve.vowel) if curve.vowel is not None else curve.key
    if curve.kind == "balance":
        count = len(curve.ticks)
        return f"<b>{name}</b>: {count} answers, balance {curve.values[-1]:+.0f}" if count else f"<b>{name}</b>"
    if curve.learned_at is not None:
        return f"<b>{name}</b>: learned at tick {curve.learned_at}"
    return f"<b>{name}</b>: not yet learned ({curve.answers} answers)"


# ---------------------------------------------------------------------- Fig 6.6


def describe_component(component: np.ndarray, *, names: Sequence[str] = CONTROL_NAMES, top: int = 3) -> str:
    """The ``top`` largest loadings of a (10,) component as text, e.g. ``"+0.71 f2, −0.52 f1, +0.31 f3"``."""
    order = np.argsort(-np.abs(component))[:top]
    return ", ".join(f"{'+' if component[i] >= 0 else '−'}{abs(component[i]):.2f} {names[i]}" for i in order)


def pca_figure(
    utterances: Utterances,
    paths: Sequence[ContextPath],
    pca: PCA,
    *,
    targets: Mapping[str, np.ndarray],
    rest: np.ndarray | None = None,
    best: Mapping[int, np.ndarray] | None = None,
    bark: np.ndarray | None = None,
    max_points: int = MAX_POINTS,
) -> go.Figure:
    """Each context's actions in the plane of the first two principal components.

    Parameters
    ----------
    utterances : Utterances
        Every uttered action; ``pca`` was fitted on them.
    paths : sequence of ContextPath
        The contexts to draw (colour: the vowel each context answered most).
    pca : PCA
        A 2-component :class:`~babbler.report.pca.PCA` of the unit-box actions.
    targets : mapping of str to ndarray, shape (10,)
        Unit-box targets per vowel, drawn as stars.
    rest : ndarray, shape (10,), optional
        The voice's rest posture, where the robot starts.
    best : mapping of int to ndarray, shape (10,), optional
        Per context id, the learner's current best action from the checkpoint.
    bark : ndarray, shape (n,), optional
        Per utterance, Bark to its target (:attr:`~babbler.report.data.Hearings.bark`) for the hover text.
    max_points : int
        Per context; longer paths are thinned evenly (first and last kept).
    """
    figure = go.Figure()
    finals: list[go.Scatter] = []  # drawn over the stars: a final dot inside its star is a vowel hit
    others = 0
    per_vowel: dict[str | None, int] = {}  # contexts answering the same vowel share its colour, not its symbol
    for path in paths:
        if path.vowel in VOWEL_COLORS:
            color = vowel_color(path.vowel)
        else:
            color, others = vowel_color(None, others), others + 1
        symbol = _PATH_SYMBOLS[per_vowel.get(path.vowel, 0) % len(_PATH_SYMBOLS)]
        per_vowel[path.vowel] = per_vowel.get(path.vowel, 0) + 1
        shown = thin(path.indices, max_points)
        xy = pca.project(utterances.actions[shown])
        group = f"context-{path.context_id}"
        name = f"context {path.context_id} → {vowel_label(path.vowel)} ({len(path.indices)})"
        figure.add_trace(go.Scatter(x=xy[:, 0], y=xy[:, 1], mode="lines", line={"color": color, "width": 1.2},
                                    opacity=0.3, legendgroup=group, showlegend=False, hoverinfo="skip"))
        fade = np.linspace(0.15, 1.0, len(shown)) if len(shown) > 1 else np.ones(1)
        custom = [[int(tick), _bark_text(None if bark is None else bark[index])]
                  for tick, index in zip(utterances.ticks[shown], shown)]
        figure.add_trace(go.Scatter(
            x=xy[:, 0], y=xy[:, 1], mode="markers", name=name, legendgroup=group,
            marker={"color": color, "size": 8, "opacity": fade, "symbol": symbol}, customdata=custom,
            hovertemplate=f"context {path.context_id}<br>tick %{{customdata[0]}}"
                          "%{customdata[1]}<extra></extra>",
        ))
        finals.append(go.Scatter(
            x=xy[-1:, 0], y=xy[-1:, 1], mode="markers", legendgroup=group, showlegend=False,
            marker={"color": color, "size": 16, "symbol": symbol, "line": {"color": "#111111", "width": 3}},
            hovertemplate=f"final action of context {path.context_id}<br>tick {int(utterances.ticks[shown[-1]])}"
                          "<extra></extra>",
        ))
    if targets:
        keys = list(targets)
        xy = pca.project(np.array([targets[k] for k in keys]))
        colors = [vowel_color(k, i) for i, k in enumerate(keys)]
        figure.add_trace(go.Scatter(
            x=xy[:, 0], y=xy[:, 1], mode="markers", name="targets",
            marker={"symbol": "star", "size": 32, "color": colors, "line": {"color": "#111111", "width": 1.5}},
            customdata=[vowel_label(k) for k in keys], hovertemplate="target %{customdata}<extra></extra>",
        ))
        # Targets often lie close together in this plane: fan their labels out around them.
        for number, (key, (x, y), color) in enumerate(zip(keys, xy, colors)):
            angle = 2 * math.pi * number / len(keys)
            figure.add_annotation(x=x, y=y, ax=75 * math.sin(angle), ay=-75 * math.cos(angle),
                                  text=f"<b>{_ipa(key)}</b>",
                                  showarrow=True, arrowhead=0, arrowwidth=1.5, arrowcolor=color, standoff=14,
                                  font={"size": 22, "color": color}, bgcolor="rgba(255,255,255,0.85)")
    for trace in finals:
        figure.add_trace(trace)
    if best:
        ids = sorted(best)
        xy = pca.project(np.array([best[i] for i in ids]))
        figure.add_trace(go.Scatter(
            x=xy[:, 0], y=xy[:, 1], mode="markers", name="learner's current best (checkpoint)",
            marker={"symbol": "diamond-open", "size": 16, "color": "#111111", "line": {"width": 2.5}},
            text=[f"context {i}" for i in ids], hovertemplate="%{text}: learner's best<extra></extra>",
        ))
    if rest is not None:
        xy = pca.project(rest[None, :])
        figure.add_trace(go.Scatter(
            x=xy[:, 0], y=xy[:, 1], mode="markers", name="rest posture (where the robot starts)",
            marker={"symbol": "square", "size": 11, "color": "#111111", "line": {"color": "#FFFFFF", "width": 1.5}},
            hovertemplate="the voice's rest posture<extra></extra>",
        ))
    ratios = pca.explained_ratio
    _style(figure, "Search trajectories of the actions, projected on their two principal components", 820)
    figure.update_xaxes(title={"text": f"PC1 ({100 * ratios[0]:.0f} % of variance): "
                                       f"{describe_component(pca.components[0])}"})
    figure.update_yaxes(title={"text": f"PC2 ({100 * ratios[1]:.0f} %): {describe_component(pca.components[1])}"},
                        scaleanchor="x", scaleratio=1)
    figure.update_layout(legend={"x": 1.02, "xanchor": "left", "y": 1.0, "yanchor": "top"}, margin={"r": 40})
    return figure


def _bark_text(value: float | None) -> str:
    """Hover text for one utterance's Bark to its target: empty when it was not heard."""
    if value is None or np.isnan(value):
        return ""
    return "<br>silent" if np.isinf(value) else f"<br>{value:.2f} Bark to its vowel"


# ---------------------------------------------------------------------- Fig 6.1


@dataclass(frozen=True)
class LearnedPoint:
    """One vowel on the formant chart (all in Hz).

    Attributes
    ----------
    vowel : str
        The vowel key.
    learned : (float, float) or None
        (F1, F2) measured on the final answer, or None when it had no formants.
    target : (float, float) or None
        (F1, F2) of the vowel's target for the robot's voice (``shared/vowels.json``).
    target_measured : (float, float) or None
        (F1, F2) of the target rendered by the mouth and measured the same way as the answer
        (:func:`~babbler.perceived_vowel.reference_formants`, what the Bark distance is taken to).
    tick : int
        The tick of the final answer.
    """

    vowel: str
    learned: tuple[float, float] | None
    target: tuple[float, float] | None
    target_measured: tuple[float, float] | None
    tick: int


_SPEAKER_PLURALS = {"man": "men", "woman": "women", "child": "children"}


def formant_figure(pb: PBTokens, points: Sequence[LearnedPoint], *, voice: str) -> go.Figure:
    """The F1–F2 vowel chart: Peterson & Barney's ``voice`` speakers and the robot's final answers.

    F2 runs right to left and F1 top to bottom (the phonetic orientation: front vowels at the
    left, open vowels at the bottom). Tokens of the vowels taught are coloured, the other
    vowels grey; the other speaker types can be switched on from the legend. An arrow goes
    from each final answer to its target.
    """
    figure = go.Figure()
    taught = [point.vowel for point in points]
    speakers = pb.speakers == voice
    plural = _SPEAKER_PLURALS.get(voice, voice)
    others_shown = False
    for key in _ordered(pb.vowels):
        chosen = speakers & (pb.vowels == key)
        if not chosen.any():
            continue
        is_taught = key in taught
        color = vowel_color(key) if is_taught else "#8C8C8C"
        figure.add_trace(go.Scatter(
            x=pb.f2[chosen], y=pb.f1[chosen], mode="markers",
            name=f"PB {plural}: {vowel_label(key)}" if is_taught else f"PB {plural}: other vowels",
            legendgroup=f"pb-{key}" if is_taught else "pb-other", showlegend=is_taught or not others_shown,
            marker={"color": color, "size": 8 if is_taught else 6, "opacity": 0.55 if is_taught else 0.4},
            hovertemplate=f"PB {plural[:-1] if plural.endswith('s') else plural} {_ipa(key)}"
                          "<br>F1 %{y:.0f} Hz<br>F2 %{x:.0f} Hz<extra></extra>",
        ))
        others_shown = others_shown or not is_taught
        if not is_taught:
            figure.add_annotation(x=float(np.mean(pb.f2[chosen])), y=float(np.mean(pb.f1[chosen])), text=_ipa(key),
                                  showarrow=False, font={"size": 20, "color": "#6E6E6E"})
    for speaker in ("man", "woman", "child"):
        chosen = pb.speakers == speaker
        if speaker == voice or not chosen.any():
            continue
        figure.add_trace(go.Scatter(
            x=pb.f2[chosen], y=pb.f1[chosen], mode="markers", visible="legendonly",
            name=f"PB {_SPEAKER_PLURALS[speaker]} (click to show)",
            marker={"color": "#BBBBBB", "size": 5, "symbol": "circle-open"},
            text=[_ipa(v) for v in pb.vowels[chosen]],
            hovertemplate=f"PB {speaker} %{{text}}<br>F1 %{{y:.0f}} Hz<br>F2 %{{x:.0f}} Hz<extra></extra>",
        ))
    with_target = [p for p in points if p.target is not None]
    if with_target:
        figure.add_trace(go.Scatter(
            x=[p.target[1] for p in with_target], y=[p.target[0] for p in with_target], mode="markers",
            name=f"target (PB mean, {voice})",
            marker={"symbol": "circle-open", "size": 30, "line": {"width": 3.5},
                    "color": [vowel_color(p.vowel, i) for i, p in enumerate(with_target)]},
            text=[vowel_label(p.vowel) for p in with_target],
            hovertemplate="target %{text}<br>F1 %{y:.0f} Hz<br>F2 %{x:.0f} Hz<extra></extra>",
        ))
    learned = [p for p in points if p.learned is not None]
    if learned:
        figure.add_trace(go.Scatter(
            x=[p.learned[1] for p in learned], y=[p.learned[0] for p in learned], mode="markers+text",
            name="final answer (LPC)", text=[f"<b>{_ipa(p.vowel)}</b>" for p in learned],
            textposition="middle right", textfont={"size": 24},
            marker={"size": 20, "color": [vowel_color(p.vowel, i) for i, p in enumerate(learned)],
                    "line": {"color": "#111111", "width": 2.5}},
            customdata=[[vowel_label(p.vowel), p.tick] for p in learned],
            hovertemplate="final answer to %{customdata[0]} (tick %{customdata[1]})"
                          "<br>F1 %{y:.0f} Hz<br>F2 %{x:.0f} Hz<extra></extra>",
        ))
    measured = [p for p in points if p.target_measured is not None]
    if measured:
        figure.add_trace(go.Scatter(
            x=[p.target_measured[1] for p in measured], y=[p.target_measured[0] for p in measured], mode="markers",
            name="target as the mouth says it (LPC)",
            marker={"symbol": "x-thin", "size": 14, "line": {"width": 3, "color": "#111111"}},
            text=[vowel_label(p.vowel) for p in measured],
            hovertemplate="target %{text}, rendered and measured<br>F1 %{y:.0f} Hz<br>F2 %{x:.0f} Hz<extra></extra>",
        ))
    for index, point in enumerate(learned):
        if point.target is None:
            continue
        figure.add_annotation(
            x=point.target[1], y=point.target[0], ax=point.learned[1], ay=point.learned[0],
            xref="x", yref="y", axref="x", ayref="y", showarrow=True, text="",
            arrowhead=3, arrowsize=1.2, arrowwidth=2.5, arrowcolor=vowel_color(point.vowel, index), standoff=14,
        )
    _style(figure, f"Final answers on the F1–F2 chart, over Peterson & Barney's {plural}", 860)
    figure.update_xaxes(title={"text": "F2 (Hz)"}, autorange="reversed", side="top")
    figure.update_yaxes(title={"text": "F1 (Hz)"}, autorange="reversed", side="right")
    figure.update_layout(legend={"orientation": "h", "x": 0.0, "xanchor": "left", "y": -0.03, "yanchor": "top"},
                         margin={"l": 40, "r": 100, "t": 160, "b": 150}, height=940)
    return figure


def _ordered(keys: np.ndarray) -> list[str]:
    seen = list(dict.fromkeys(keys.tolist()))
    return [k for k in VOWEL_KEYS if k in seen] + [k for k in seen if k not in VOWEL_KEYS]

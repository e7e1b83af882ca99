"""The report page: three figures, the robot's metadata, self-contained (no network)."""

import re
from html.parser import HTMLParser

import numpy as np
import pytest

from babbler.body import Body
from babbler.report import FIGURE_IDS, NothingToReport, build_report, collect_report, render_report, write_report
from babbler.report import figures
from babbler.store import NotFoundError, TickRecord, open_store

from report_db import write_robot


class _Tags(HTMLParser):
    """Every start tag with its attributes; the bodies of <script> and <style> are not parsed as HTML."""

    def __init__(self):
        super().__init__()
        self.tags = []
        self.ids = []

    def handle_starttag(self, tag, attrs):
        self.tags.append((tag, dict(attrs)))
        self.ids += [value for name, value in attrs if name == "id"]


def _parse(page):
    parser = _Tags()
    parser.feed(page)
    return parser


@pytest.fixture(scope="module")
def report_page(tmp_path_factory):
    path = tmp_path_factory.mktemp("page") / "report.sqlite3"
    with open_store(path, durability="rewards") as store:
        robot = write_robot(store)
        return build_report(store, robot)


def test_the_page_has_the_three_figures_once_each(report_page):
    page = report_page
    parsed = _parse(page)
    for figure_id in FIGURE_IDS:
        assert parsed.ids.count(figure_id) == 1, figure_id
        assert parsed.ids.count(f"section-{figure_id}") == 1
    assert page.index('id="learning"') < page.index('id="trajectory"') < page.index('id="formants"')
    # (plotly's JSON escapes non-ASCII characters, hence "F1" and not "F1–F2")
    for title in ("Learning per vowel: how far each answer sounds", "Search trajectories of the actions",
                  "Final answers on the F1"):
        # layout.title is a {"text": …} dict (its other keys, e.g. "font", may come first)
        assert re.search(r'"title":\{(?:[^{}]|\{[^{}]*\})*?"text":"' + re.escape(title), page), title
    assert len(re.findall(r"\* plotly\.js v\d", page)) == 1  # the library is inlined exactly once


def test_the_page_needs_no_network(report_page):
    page = report_page
    parsed = _parse(page)
    for tag, attrs in parsed.tags:
        for name in ("src", "href"):
            value = (attrs.get(name) or "").strip().lower()
            assert not value.startswith(("http:", "https:", "//")), (tag, name, value)
    assert not any(tag == "link" for tag, _ in parsed.tags)
    assert not any(tag == "script" and "src" in attrs for tag, attrs in parsed.tags)
    # plotly.js's own source mentions URLs (its logo link, map tiles) as JavaScript strings; outside the
    # scripts the page must not name any in an attribute.
    markup = re.sub(r"<script\b[^>]*>.*?</script>", "", page, flags=re.DOTALL | re.IGNORECASE)
    for pattern in ('src="http', "src='http", 'href="http', "href='http", "@import", "url(http"):
        assert pattern not in markup.lower(), pattern


def test_the_page_shows_the_robot_and_what_it_learned(report_page):
    page = report_page
    parsed = _parse(page)
    assert ("html", {"lang": "en"}) in parsed.tags
    for fact in ("Ada", "default", "child", "/ɑ/ car", "/ɪ/ bit", "stage2"):
        assert fact in page
    assert "What it learned" in page
    assert "thesis Figs 6.3, 6.4" in page and "thesis Fig. 6.6" in page and "thesis Fig. 6.1" in page
    assert page.count('<p class="caption">') >= 3
    assert "docs/learning.md, section “What learned means”" in page
    for header in ("learned at tick", "now", "last answer F1, F2 (Hz)", "target F1, F2 (Hz)"):
        assert f"<th>{header}</th>" in page or f'<th scope="col">{header}</th>' in page, header
    # one meaning of "learned": nothing outside plotly.js speaks of convergence or of the ST-1 level
    ours = re.sub(r"<script\b[^>]*>.*?</script>", "", page, flags=re.DOTALL | re.IGNORECASE)
    figures_json = re.findall(r"Plotly\.newPlot\((.*?)\)\s*\}", page, flags=re.DOTALL)
    for text in [ours, *figures_json]:
        assert "converge" not in text.lower() and "ST-1" not in text and "start distance" not in text


def test_figures_follow_the_data(store, robot):
    data = collect_report(store, robot)
    learning = figures.learning_figure(data.curves, data.utterances)
    layout = learning.to_dict()["layout"]
    assert isinstance(layout["title"], dict) and layout["title"]["text"].startswith("Learning per vowel")
    for axis in ("yaxis", "yaxis2"):
        assert layout[axis].get("type") != "log" and layout[axis]["range"] == [0.0, pytest.approx(4.2)]
    assert all(curve.learned_at is not None for curve in data.curves)
    assert [a["text"] for a in layout["annotations"][:2]] == [
        f"<b>/ɑ/ car</b>: learned at tick {data.curves[0].learned_at}",
        f"<b>/ɪ/ bit</b>: learned at tick {data.curves[1].learned_at}",
    ]
    levels = [trace for trace in learning.data if trace.legendgroup == "level"]
    assert len(levels) == 2 and all(list(trace.y) == [1.0, 1.0] for trace in levels)
    assert levels[0].name == "learned: within 1 Bark and heard as the vowel"
    markers = [trace for trace in learning.data if trace.mode == "markers"]
    assert {"Good, learned", "Bad, not learned", "no reward, learned"} <= {trace.name for trace in markers}
    for trace in markers:  # filled when learned, open when not
        assert trace.marker.symbol.endswith("-open") == trace.name.endswith("not learned")
    shown = [trace.legendgroup for trace in learning.data if trace.showlegend is not False]
    assert len(shown) == len(set(shown)) and "level" in shown  # one legend entry each, not one per panel
    # every learned answer drawn is filled, and the filled ones are exactly the learned ones
    for number, curve in enumerate(data.curves):
        filled = sum(len(t.x) for t in markers if t.xaxis == ("x" if number == 0 else f"x{number + 1}")
                     and t.name.endswith(", learned"))
        assert filled == int(curve.learned.sum())

    trajectory = figures.pca_figure(data.utterances, data.paths, data.pca, targets=data.targets, rest=data.rest)
    stars = next(trace for trace in trajectory.data if trace.name == "targets")
    expected = data.pca.project(np.stack([data.targets["a"], data.targets["i"]]))
    np.testing.assert_allclose(np.column_stack([stars.x, stars.y]), expected)
    assert trajectory.layout.yaxis.scaleanchor == "x"
    assert trajectory.layout.title.text

    formants = figures.formant_figure(data.pb, data.learned, voice="child")
    assert formants.layout.xaxis.autorange == "reversed" and formants.layout.yaxis.autorange == "reversed"
    assert formants.layout.xaxis.title.text == "F2 (Hz)" and formants.layout.yaxis.title.text == "F1 (Hz)"
    learned = next(trace for trace in formants.data if trace.name.startswith("final answer"))
    assert len(learned.x) == 2
    assert {"PB children: /ɑ/ car", "PB children: /ɪ/ bit", "PB children: other vowels"} <= {
        trace.name for trace in formants.data}
    arrows = [a for a in formants.layout.annotations if a.showarrow]
    assert [(a.x, a.y) for a in arrows] == [(p.target[1], p.target[0]) for p in data.learned]


def test_the_learned_vowels_are_the_final_answers_measured(store, robot):
    data = collect_report(store, robot)
    assert [point.vowel for point in data.learned] == ["a", "i"]
    for point in data.learned:
        last = data.utterances.ticks[data.utterances.targets == point.vowel].max()
        assert point.tick == last
        f1, f2 = point.learned
        target_f1, target_f2 = point.target
        assert f1 == pytest.approx(target_f1, rel=0.2) and f2 == pytest.approx(target_f2, rel=0.2)
    np.testing.assert_array_equal(data.rest, Body("child").rest_action)


def test_a_human_teachers_robot_without_vowel_tags_gets_reward_balance_curves(tmp_path):
    with open_store(tmp_path / "human.sqlite3", durability="rewards") as store:
        robot = write_robot(store, human=True, answers=8)
        data = collect_report(store, robot)
        page = render_report(data)
    assert [curve.kind for curve in data.curves] == ["balance", "balance"]
    assert [curve.key for curve in data.curves] == ["context 0", "context 1"]
    assert data.learned == [] and data.targets == {} and not data.hearings.heard.any()
    learning = figures.learning_figure(data.curves, data.utterances)
    assert learning.layout.yaxis.title.text == "reward balance (good − bad)"
    assert learning.layout.title.text.startswith("Learning: running reward balance")
    assert "running balance of rewards" in page
    assert all(f'id="{figure_id}"' in page for figure_id in FIGURE_IDS)


def test_a_human_teacher_who_tags_the_vowel_gets_a_bark_curve(tmp_path):
    with open_store(tmp_path / "tagged.sqlite3", durability="rewards") as store:
        robot = write_robot(store, human=True, tagged=True)
        data = collect_report(store, robot)
        page = render_report(data)
    assert np.isnan(data.utterances.distances).all()  # the human teacher gave no distance, only the vowel
    assert [(curve.key, curve.kind) for curve in data.curves] == [("a", "bark"), ("i", "bark")]
    for curve in data.curves:
        assert curve.learned_at is not None and curve.learned[-1]
        assert np.all(np.isfinite(curve.values)) and curve.values[-1] < 1.0
    assert "running balance of rewards" not in page
    learning = figures.learning_figure(data.curves, data.utterances)
    assert learning.layout.annotations[0].text == f"<b>/ɑ/ car</b>: learned at tick {data.curves[0].learned_at}"
    summary = data.curves[0]
    assert f'<td class="number">{summary.learned_at}</td>' in page
    assert f"{summary.recent_bark:.2f} Bark" in page


def test_a_vowel_not_yet_learned_says_so(tmp_path):
    with open_store(tmp_path / "early.sqlite3", durability="rewards") as store:
        robot = write_robot(store, answers=3)  # 3 answers: 0, 20 and 36 % of the way from rest to the target
        data = collect_report(store, robot)
        page = render_report(data)
    assert [curve.learned_at for curve in data.curves] == [None, None]
    learning = figures.learning_figure(data.curves, data.utterances)
    assert learning.layout.annotations[0].text == "<b>/ɑ/ car</b>: not yet learned (3 answers)"
    assert "not yet learned" in page


def test_an_unreadable_checkpoint_is_a_note_not_a_failure(store, robot):
    store.save_checkpoint(robot, 61, {"brain": {"version": 999}})
    data = collect_report(store, robot)
    assert data.best == {} and data.checkpoint_tick == 61
    assert len(data.notes) == 1 and "could not be read" in data.notes[0]
    assert "could not be read" in render_report(data)


def test_unknown_robot_and_silent_robot(store, robot):
    with pytest.raises(NotFoundError):
        build_report(store, robot + 100)
    quiet = store.create_robot("Quiet", "default", "man", {})
    with pytest.raises(NothingToReport, match="not uttered anything"):
        build_report(store, quiet)
    session = store.start_session(quiet, "stage2", {"vowels": ["a"]})
    context = np.zeros(725, dtype=np.float32)
    store.record_tick(TickRecord(session, quiet, 0, 0, True, context, None, None, "stage2", None, None, 0.0))
    with pytest.raises(NothingToReport, match="1 silent ticks"):
        build_report(store, quiet)


def test_write_report_writes_utf8(store, robot, tmp_path):
    path = write_report(store, robot, tmp_path / "out" / "report.html")
    text = path.read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>") and text.rstrip().endswith("</html>")
    assert "/ɑ/" in text

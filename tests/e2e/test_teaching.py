"""The teaching screen against the real server: robots, sound, rewards, microphone, plots, demo.

The page is opened with ``?probe``: ``window.babblerProbe.teaching`` reports what it did (see
frontend/src/diagnostics.ts): each sound played (``performance.now()`` right after
``source.start()`` and when it ended, the analyser's peak RMS), each click or key, each ack,
each tick state, each microphone block sent. ``?robot=<id>`` chooses a robot made through REST.
"""

from __future__ import annotations

import json
import re
import statistics
import threading
import time

import numpy as np
import pytest
from pagewait import wait_js
from playwright.sync_api import Page, expect
from websockets.sync.client import connect

from babbler.body import Body
from babbler.brain.babbling import ROBOT_LEARNER

PROBE = "window.babblerProbe.teaching"


def probe(page: Page, what: str):
    return page.evaluate(f"{PROBE}.{what}")


def start(page: Page) -> None:
    """Click Start; connected once plotly.js is loaded (its parse takes seconds on a busy machine)."""
    page.get_by_test_id("start").click()
    expect(page.get_by_test_id("conn-state")).to_have_text("connected", timeout=30_000)


def wait_for_play(page: Page, after_id: int = 0, ended: bool = True, timeout: float = 15_000) -> dict:
    """The first robot utterance with an id above ``after_id`` that started (and ended, unless not asked)."""
    condition = f"p.kind === 0 && p.utteranceId > {after_id} && p.startedAt !== null" + (" && p.endedAt !== null" if ended else "")
    wait_js(page, f"{PROBE}.plays.some(p => {condition})", timeout=timeout)
    return page.evaluate(f"{PROBE}.plays.find(p => {condition})")


def last_click_and_ack(page: Page, label: str, timeout: float = 10_000) -> tuple[dict, dict, int]:
    """The newest click of ``label``, its ack, and the utterance that had last started before the click."""
    wait_js(
        page,
        f"""(() => {{ const c = {PROBE}.clicks.filter(c => c.label === '{label}').at(-1);
                      return c && c.outcome === 'send' && {PROBE}.acks.some(a => a.utterance_id === c.utteranceId && a.label === '{label}'); }})()""",
        timeout=timeout,
    )
    return page.evaluate(
        f"""(() => {{ const c = {PROBE}.clicks.filter(c => c.label === '{label}').at(-1);
                      const a = {PROBE}.acks.find(a => a.utterance_id === c.utteranceId && a.label === '{label}');
                      const heard = {PROBE}.plays.filter(p => p.kind === 0 && p.startedAt !== null && p.startedAt <= c.at).at(-1);
                      return [c, a, heard.utteranceId]; }})()"""
    )


def trace_points(page: Page, plot_id: str) -> list[int]:
    """Points per trace of a plotly chart (its div's ``data``)."""
    return page.evaluate(f"(document.getElementById('{plot_id}').data || []).map(t => (t.x || []).length)")


def test_create_a_robot_hear_it_and_reward_it(page: Page, watch, shot, api) -> None:
    page.goto("/?probe")
    # Creating a robot from the page.
    page.get_by_test_id("robot-name").fill("Ada")
    page.get_by_test_id("robot-learner").select_option(ROBOT_LEARNER)  # the catalog's first, preselected
    page.get_by_test_id("robot-voice").select_option("man")
    page.get_by_test_id("create-robot").click()
    expect(page.get_by_test_id("robot-message")).to_have_text(re.compile(rf"^Created Ada \(robot \d+, {ROBOT_LEARNER}, man\)"))
    robot_id = int(page.get_by_test_id("robot-select").input_value())
    assert any(r["id"] == robot_id and r["name"] == "Ada" and r["voice"] == "man" for r in api.robots())

    start(page)
    expect(page.get_by_test_id("teacher")).to_have_text("you")

    # An utterance is played: the analyser after the source saw its energy.
    # (At 1 s ticks the next utterance may start a few ms before this one ends and cut its tail.)
    first = wait_for_play(page)
    assert first["sampleRate"] == 11025 and first["samples"] == 11025
    assert first["peakRms"] > 0.01, json.dumps(probe(page, "plays"))  # about 0.04 measured (the mouth's output gain is 0.05)
    # It played its whole second (the 'ended' event may come late on a busy machine).
    assert first["interrupted"] or first["endedAt"] - first["startedAt"] >= 950, first

    # A click rewards the utterance that was heard; the ack names it.
    page.get_by_test_id("reward-good").click()
    click, ack, heard = last_click_and_ack(page, "good")
    assert click["source"] == "click"
    assert click["utteranceId"] == heard == ack["utterance_id"]
    assert ack["status"] == "applied" and ack["request_id"] == 1
    expect(page.get_by_test_id("reward-feedback")).to_have_text(f"Good → utterance #{heard} ✓ applied")
    expect(page.get_by_test_id("announcer")).to_have_text(f"Good → utterance #{heard} ✓ applied")

    # So does a keyboard shortcut, for the next utterance.
    wait_for_play(page, after_id=heard)
    page.keyboard.press("b")
    click, ack, heard2 = last_click_and_ack(page, "bad")
    assert click["source"] == "key"
    assert click["utteranceId"] == heard2 == ack["utterance_id"] > heard
    assert ack["status"] == "applied"
    expect(page.get_by_test_id("reward-feedback")).to_have_text(f"Bad → utterance #{heard2} ✓ applied")

    # Undo (U) takes the last one back.
    page.keyboard.press("u")
    wait_js(page, f"{PROBE}.undoAcks.length === 1")
    undo = probe(page, "undoAcks[0]")
    assert undo["undone"] is True and undo["utterance_id"] == heard2
    expect(page.get_by_test_id("reward-feedback")).to_have_text(
        f"Bad → utterance #{heard2} ↶ undone (struck from the history and the balance; the robot keeps what it learned)")

    # The charts are drawn and follow the ticks.
    wait_js(page, "(document.getElementById('plot-convergence').data || [[]])[0]?.x?.length >= 2", timeout=10_000)
    before = trace_points(page, "plot-convergence")[0]
    ticks_before = len(probe(page, "states"))
    wait_js(page, f"{PROBE}.states.length >= {ticks_before + 2}", timeout=10_000)
    wait_js(page, f"document.getElementById('plot-convergence').data[0].x.length > {before}", timeout=5_000)
    assert trace_points(page, "plot-spectrum")[0] == 128
    vowels = page.evaluate("document.getElementById('plot-vowels').data.map(t => [t.uid, t.x.length])")
    assert dict(vowels)["pb-a"] > 10 and dict(vowels)["targets"] == 5 and dict(vowels)["robot-latest"] == 1
    vowel_layout = page.evaluate("(() => { const l = document.getElementById('plot-vowels').layout; "
                                 "return [l.xaxis.range, l.yaxis.range, l.title.text]; })()")
    assert vowel_layout[0][0] > vowel_layout[0][1] and vowel_layout[1][0] > vowel_layout[1][1]  # both reversed
    assert vowel_layout[2] == "Vowel chart (F1–F2, man)"
    shot("teaching-human-1920")

    # For screen readers and the keyboard: shortcuts declared on the buttons, a polite live region.
    for label, key in (("good", "G"), ("none", "N"), ("bad", "B")):
        button = page.get_by_test_id(f"reward-{label}")
        expect(button).to_have_attribute("aria-keyshortcuts", key)
        expect(button.locator("kbd")).to_have_text(key)
    expect(page.get_by_test_id("announcer")).to_have_attribute("aria-live", "polite")

    # The gallery replays what a context has learned (fetch → decodeAudioData → the same player).
    page.get_by_test_id("load-gallery").click()
    expect(page.get_by_test_id("gallery").get_by_role("button").first).to_be_visible()
    page.get_by_test_id("gallery").get_by_role("button").first.click()
    wait_js(page, f"{PROBE}.plays.some(p => p.kind === -1 && p.endedAt !== null)", timeout=10_000)
    replay = page.evaluate(f"{PROBE}.plays.find(p => p.kind === -1)")
    assert replay["peakRms"] > 0.005 and replay["samples"] > 0, replay

    page.set_viewport_size({"width": 1280, "height": 720})
    page.evaluate("window.scrollTo(0, 0)")
    page.wait_for_timeout(400)
    shot("teaching-human-1280x720-screen", full_page=False)
    shot("teaching-human-1280")

    # Export the brain, import it back as a new robot.
    brain = page.request.get(f"/api/robots/{robot_id}/brain")
    assert brain.ok and brain.headers["content-type"] == "application/octet-stream"
    page.get_by_test_id("import-brain").set_input_files(
        files=[{"name": "ada.brain", "mimeType": "application/octet-stream", "buffer": brain.body()}])
    # A re-import asks for a new name (robot names are unique).
    expect(page.get_by_test_id("robot-message")).to_have_text(re.compile(r"a robot named 'Ada' exists already"))
    page.get_by_test_id("import-name").fill("Ada copy")
    page.get_by_test_id("import-as").click()
    expect(page.get_by_test_id("robot-message")).to_have_text(re.compile(r"^Imported Ada copy as robot \d+\."))
    # That 409 was the server's answer to the re-import, expected: the rest must be clean.
    refused = [r for r in watch.failed_responses if r.startswith("409 ") and r.endswith("/api/robots/import")]
    assert len(refused) == 1
    watch.failed_responses.remove(refused[0])
    watch.console_errors[:] = [e for e in watch.console_errors if "409 (Conflict)" not in e or "/api/robots/import" not in e]
    assert len(api.robots()) == len({r["id"] for r in api.robots()}) and int(page.get_by_test_id("robot-select").input_value()) != robot_id
    assert page.evaluate("window.babblerProbe.errors") == []
    assert probe(page, "protocolErrors") == [] and probe(page, "serverErrors") == []
    watch.assert_clean()


def silent_schedule(server_url: str, robot_id: int, ticks: int, out: dict[int, tuple[int | None, bool]]) -> None:
    """Tick by tick, the (context id, is new) of robot ``robot_id`` hearing nothing but silence,
    at 0.1 s ticks, through a plain WebSocket client (no page, no microphone)."""
    with connect(server_url.replace("http://", "ws://") + f"/ws/robots/{robot_id}", open_timeout=10) as ws:
        ws.send(json.dumps({"type": "hello", "protocol": 1}))
        ws.send(json.dumps({"type": "pacing", "mode": "continuous", "tick_seconds": 0.1}))
        deadline = time.monotonic() + 30
        while len(out) < ticks and time.monotonic() < deadline:
            message = ws.recv(timeout=10)
            if isinstance(message, str) and (state := json.loads(message))["type"] == "state":
                out[state["tick"]] = (state["context_id"], state["is_new_context"])


def test_the_microphone_gives_the_robot_a_context(vowel_page: Page, shot, server) -> None:
    """The fake microphone's /a/, sent under push-to-talk, becomes the robot's context.

    The robot makes new contexts in plain silence too (its context normaliser is still
    settling), so "a new context appeared" proves nothing. The control is a twin: a robot
    with the same seed that hears only silence gives the context sequence of silence, tick by
    tick (the brain is a deterministic function of its inputs); the taught robot must follow
    it exactly until the teacher talks, and leave it once the vowel arrives.
    """
    page = vowel_page
    seed = 20260101
    twin, robot = (page.request.post("/api/robots", data={"name": name, "learner": "default", "voice": "man", "seed": seed}).json()
                   for name in ("Twin", "Listener"))
    silence: dict[int, tuple[int | None, bool]] = {}
    control = threading.Thread(target=silent_schedule, args=(server.url, twin["id"], 40, silence), daemon=True)
    control.start()

    page.goto(f"/?probe&robot={robot['id']}")
    expect(page.get_by_test_id("robot-select")).to_have_value(str(robot["id"]))
    start(page)
    page.get_by_test_id("tick-seconds").fill("0.2")
    page.get_by_test_id("apply-pacing").click()
    expect(page.get_by_test_id("mic-state")).to_have_text("hold Space or the button to talk", timeout=10_000)
    # Nothing is sent before the teacher talks.
    wait_js(page, f"{PROBE}.states.length >= 6", timeout=10_000)
    assert probe(page, "micBlocks") > 5 and probe(page, "micSent") == 0

    # Push-to-talk: hold Space (the focus is on a button: Space is the talk key there too).
    page.keyboard.down("Space")
    try:
        wait_js(page, f"{PROBE}.micSent >= 10", timeout=10_000)
        page.wait_for_timeout(1000)
    finally:
        page.keyboard.up("Space")
    first_sent = probe(page, "micSentAt[0]")
    control.join(30)
    assert len(silence) >= 40, "the silent twin ticked"
    states = {s["tick"]: s for s in probe(page, "states")}
    before = [t for t, s in states.items() if s["at"] < first_sent and t in silence]
    after = [t for t, s in states.items() if s["at"] > first_sent + 300 and t in silence]
    assert before and after, (sorted(states), sorted(silence))
    assert all((states[t]["context_id"], states[t]["is_new_context"]) == silence[t] for t in before), \
        "before the teacher talks, the robot lives exactly as its silent twin"
    diverged = [t for t in after if (states[t]["context_id"], states[t]["is_new_context"]) != silence[t]]
    assert diverged, f"the teacher's /a/ changed nothing: {[(t, states[t]['context_id'], silence[t]) for t in after]}"
    first = diverged[0]
    print(f"\nmicrophone: the robot left its silent twin at tick {first} (teacher's /a/ sent from about tick "
          f"{min(after)}): context {states[first]['context_id']} new={states[first]['is_new_context']} "
          f"vs silence {silence[first]}")
    # The page says which context the teacher's voice landed in (and when it was a new one).
    expect(page.get_by_test_id("voice-contexts")).to_contain_text("Your voice → context")
    shot("microphone-push-to-talk", page)

    # Voice activity: frames go out without Space while the vowel sounds.
    sent = probe(page, "micSent")
    page.get_by_test_id("mic-voice").click()
    wait_js(page, f"{PROBE}.micSent >= {sent + 8}", timeout=10_000)

    # Never while the robot's own utterance plays (the page must not feed its voice back).
    plays = [p for p in probe(page, "plays") if p["startedAt"] is not None]
    for at in probe(page, "micSentAt"):
        for p in plays:
            end = p["endedAt"] if p["endedAt"] is not None else float("inf")
            assert not (p["startedAt"] < at < end), f"a microphone block was sent at {at} while sound {p} played"
    page.get_by_test_id("mic-off").click()
    expect(page.get_by_test_id("mic-state")).to_have_text("Microphone off")
    assert probe(page, "protocolErrors") == [] and probe(page, "serverErrors") == []


def test_synthetic_teacher_demo(page: Page, watch, shot, api) -> None:
    # A child's voice (the app's default): its learner homes in on /a/ within ~40 answers; a man's
    # needs ~80 (his vowels lie closer to his rest posture relative to the babbling prior's width).
    robot = api.create_robot("Demo", voice="child")
    page.goto(f"/?probe&robot={robot['id']}")
    start(page)
    # The classroom demo: a synthetic teacher for /a/, no errors, fast ticks.
    page.get_by_test_id("teacher-mode").select_option("stage2")
    for vowel in ("e", "i", "ae", "u"):
        page.get_by_test_id(f"vowel-{vowel}").click()
    expect(page.get_by_test_id("vowel-a")).to_have_attribute("aria-pressed", "true")
    page.get_by_test_id("error-rate").fill("0")
    page.get_by_test_id("tick-seconds").fill("0.1")
    page.get_by_test_id("apply-pacing").click()
    expect(page.get_by_test_id("pacing")).to_have_text("continuous, 0.1 s")
    page.get_by_test_id("apply-teacher").click()
    expect(page.get_by_test_id("teacher")).to_have_text("synthetic")
    expect(page.get_by_test_id("reward-good")).to_be_disabled()  # the synthetic teacher rewards

    first_tick = probe(page, "states.at(-1).tick")
    wait_js(page, f"{PROBE}.states.filter(s => s.distance !== null).length >= 2", timeout=15_000)
    wait_js(page, "(document.getElementById('plot-convergence').data || []).some(t => t.uid === 'dist-a')", timeout=5_000)
    early = sum(trace_points(page, "plot-convergence"))
    # A synthetic reward comes after the 1 s utterance has played, so 0.1 s ticks still give about
    # one judged answer per 1.2 s; the learner straddles its target before homing in (about 50 answers).
    wait_js(page, f"{PROBE}.states.filter(s => s.tick > {first_tick} && s.distance !== null).length >= 48",
            timeout=90_000)
    page.wait_for_timeout(400)  # the charts redraw at most 4 times a second
    late = sum(trace_points(page, "plot-convergence"))
    assert late > early, "the convergence curve grows with the ticks"
    draws = page.evaluate("window.babblerProbe.plotDraws")
    assert draws["plot-convergence"]["extend"] >= 1, draws  # appended with Plotly.extendTraces
    assert draws["plot-pca"]["react"] >= 2, draws  # redrawn with Plotly.react
    pca = sum(trace_points(page, "plot-pca")[:-1])
    assert pca >= 2, "the PCA trajectory has the robot's actions"
    assert page.evaluate("document.getElementById('plot-pca').data.some(t => t.uid.startsWith('target-'))")
    # Beside the utterances' zigzag, the learner's estimate: the line a classroom watches close in.
    assert page.evaluate("document.getElementById('plot-convergence').data.some(t => t.uid === 'est-a')")
    shot("synthetic-demo")

    states = [s for s in probe(page, "states") if s["tick"] > first_tick]
    distances = [s["distance"] for s in states if s["distance"] is not None and s["target"] == "a"]
    n = max(1, len(distances) // 3)
    head, tail = statistics.mean(distances[:n]), statistics.mean(distances[-n:])
    print(f"\nsynthetic /a/ demo, {len(states)} ticks at 0.1 s: {len(distances)} judged utterances, "
          f"distance {distances[0]:.3f} → {distances[-1]:.3f} (mean of first third {head:.3f}, last third {tail:.3f}), "
          f"contexts {sorted({s['context_id'] for s in states if s['distance'] is not None})}")
    print(" ".join(f"{s['context_id']}:{s['distance']:.2f}" for s in states if s["distance"] is not None))
    print("estimates", " ".join(f"{s['estimate_distance']:.2f}" for s in states
                                if s["distance"] is not None and s["estimate_distance"] is not None))
    assert probe(page, "protocolErrors") == [] and probe(page, "serverErrors") == []
    watch.assert_clean()
    # What the robot learned: its /a/ context's best action (the learner's estimate), against the
    # teacher's distance of the rest posture it started from. The utterances' own distances are no
    # measure of it: a bisection learner's cut moves cross the target, half of them away from it
    # (this run's curve is printed above).
    body = Body("child")
    target, rest = body.target_action("a"), body.rest_action
    contexts = {s["context_id"] for s in states if s["distance"] is not None and s["target"] == "a"}
    learned = [c for c in api.gallery(robot["id"]) if c["context_id"] in contexts]
    assert learned, "the /a/ context is in the gallery"
    best = min(float(np.linalg.norm(np.asarray(c["action"]) - target)) for c in learned)
    start_distance = float(np.linalg.norm(rest - target))
    print(f"best estimate of /a/ at {best:.3f} from the target (rest posture: {start_distance:.3f})")
    assert best < start_distance / 2, f"the robot's /a/ came closer ({start_distance:.3f} → {best:.3f})"


def test_create_works_before_or_without_the_servers_lists(page: Page, shot) -> None:
    """A robot can be created while GET /api/catalog has not answered (here: it never does): the
    page says the lists are missing and Create falls back to the server's defaults instead of
    sending empty choices."""
    page.route("**/api/catalog", lambda route: route.abort())
    page.goto("/?probe")
    expect(page.get_by_test_id("robot-message")).to_contain_text("The server's lists are missing")
    page.get_by_test_id("robot-name").fill("Early")
    page.get_by_test_id("create-robot").click()
    expect(page.get_by_test_id("robot-message")).to_have_text(re.compile(rf"^Created Early \(robot \d+, {ROBOT_LEARNER}, child\)"))
    shot("create-without-catalog")


def test_keyboard_alone_and_the_latency_from_a_reward_to_the_next_utterance(page: Page, watch, shot) -> None:
    """Keyboard only: Tab to the form, create a robot, Enter on Start (the focus goes there). Then,
    in turn-taking, how long from a click on Good to the next utterance starting (reported, not
    asserted): ``performance.now()`` in the click handler → right after the next ``source.start()``."""
    page.goto("/?probe")
    for _ in range(40):
        page.keyboard.press("Tab")
        if page.evaluate("document.activeElement?.dataset.testid") == "robot-name":
            break
    else:
        pytest.fail("Tab never reached the robot's name field")
    page.keyboard.type("Quick")
    page.keyboard.press("g")  # typing in a field: not a reward
    page.keyboard.press("Tab")
    assert page.evaluate("document.activeElement.dataset.testid") == "robot-learner"
    page.keyboard.press("Tab")
    assert page.evaluate("document.activeElement.dataset.testid") == "robot-voice"
    page.keyboard.press("Tab")
    assert page.evaluate("document.activeElement.dataset.testid") == "create-robot"
    page.keyboard.press("Enter")
    expect(page.get_by_test_id("robot-message")).to_have_text(re.compile(r"^Created Quickg "))
    expect(page.get_by_test_id("start")).to_be_focused()
    outline = page.evaluate("getComputedStyle(document.activeElement).outlineStyle + ' ' + getComputedStyle(document.activeElement).outlineWidth")
    assert outline == "solid 4px", "the focus is visible"
    page.keyboard.press("Enter")
    expect(page.get_by_test_id("conn-state")).to_have_text("connected", timeout=30_000)

    page.get_by_test_id("pacing-mode").select_option("turn-taking")
    page.get_by_test_id("tick-seconds").fill("0.1")
    page.get_by_test_id("apply-pacing").click()
    expect(page.get_by_test_id("pacing")).to_have_text("turn-taking, 0.1 s")
    last = wait_for_play(page)["utteranceId"]
    latencies = []
    t0 = time.monotonic()
    for _ in range(20):
        # The newest utterance, 0.4 s into it. (A teacher would listen to its end; the click is
        # earlier here to keep the suite short: in turn-taking the server starts the next tick on the
        # reward's commit either way, so the path measured is the same. 0.4 s also keeps clicks
        # apart by more than the page's 350 ms double-click debounce.)
        play = wait_for_play(page, after_id=last - 1, ended=False)
        wait_js(page, f"performance.now() - {play['startedAt']} >= 400")
        page.get_by_test_id("reward-good").click()
        clicked = probe(page, "clicks.at(-1)")
        assert clicked["outcome"] == "send" and clicked["utteranceId"] == play["utteranceId"]
        following = wait_for_play(page, after_id=play["utteranceId"], ended=False, timeout=10_000)
        latencies.append(following["startedAt"] - clicked["at"])
        last = following["utteranceId"]
    latencies.sort()
    p50 = statistics.median(latencies)
    p90 = latencies[int(0.9 * (len(latencies) - 1))]
    print(f"\nclick → next utterance playing (turn-taking, {len(latencies)} clicks in {time.monotonic() - t0:.1f} s): "
          f"p50 {p50:.0f} ms, p90 {p90:.0f} ms, min {latencies[0]:.0f} ms, max {latencies[-1]:.0f} ms; "
          f"plotly.js loaded in {page.evaluate('window.babblerProbe.plotlyLoadMs'):.0f} ms")
    acks = probe(page, "acks")
    assert len(acks) == 20 and all(a["status"] == "applied" for a in acks)

    # P pauses and resumes.
    page.keyboard.press("p")
    expect(page.get_by_test_id("paused")).to_have_text("paused")
    expect(page.get_by_test_id("pause")).to_have_attribute("aria-pressed", "true")
    page.keyboard.press("p")
    expect(page.get_by_test_id("paused")).not_to_have_text("paused")
    shot("turn-taking")
    assert probe(page, "protocolErrors") == [] and probe(page, "serverErrors") == []
    watch.assert_clean()

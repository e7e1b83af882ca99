"""``babbler say --robot ID --context VOWEL``: replay what a trained robot learned."""

import numpy as np
import soundfile

from babbler.brain.replay import learned_action
from babbler.brain.training import TrainingRequest, train
from babbler.cli import main
from babbler.store import open_store


def test_say_replays_the_learned_vowel_of_a_context(tmp_path, capsys):
    db = tmp_path / "robots.sqlite3"
    outcome = train(TrainingRequest(vowels=("a", "i"), teacher="stage2", max_ticks=120, db=db, seed=2), progress=False)
    robot = outcome["robot"]
    with open_store(db) as store:
        learned = learned_action(store, robot, "i")
    assert learned.found_by == "the teacher's record" and learned.voice == "child"
    assert learned.action.shape == (10,) and np.all((learned.action >= 0) & (learned.action <= 1))

    out = tmp_path / "i.wav"
    assert main(["say", "--robot", str(robot), "--context", "i", "--db", str(db), "-o", str(out)]) == 0
    audio, rate = soundfile.read(out)
    assert rate == 11025 and audio.shape == (11025,) and np.sqrt(np.mean(audio**2)) > 1e-3
    assert "robot" in capsys.readouterr().out

    assert main(["say", "--robot", "999", "--context", "i", "--db", str(db), "-o", str(out)]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert main(["say", "--robot", str(robot), "--db", str(db), "-o", str(out)]) == 2

"""What ``babbler train`` and ``babbler bench train`` say was learned: the one criterion of babbler.perceived_vowel."""

from babbler.bench.train import _summarise
from babbler.brain.training import TrainingRequest, train
from babbler.perceived_vowel import LEARNED_BARK


def test_training_says_when_each_vowel_sounded_learned_and_whether_it_held(tmp_path):
    outcome = train(TrainingRequest(vowels=("a", "i"), teacher="listener", voice="man", max_ticks=400, seed=1,
                                    db=tmp_path / "r.sqlite3"), progress=False)
    assert outcome["learner"] == "preference" and outcome["voice"] == "man"
    for vowel in ("a", "i"):
        result = outcome["vowels"][vowel]
        # Learned: an answer within 1 Bark, heard as the vowel; held: every answer of the last 100 ticks so.
        assert result["learned_at"] is not None and 1 <= result["answers_to_learn"] <= result["answers"]
        assert result["held"] == (result["recent_learned"] == 1.0) and result["recent_learned"] >= 0.8
        assert result["recent_bark"] <= LEARNED_BARK
    assert 0 <= outcome["silent"] <= outcome["answers"] and outcome["ticks"] <= 400


def test_the_bench_summary_counts_learned_held_and_identified_runs_per_voice():
    def run(seed, voice, needed, heard_as):
        vowel = {"answers_to_learn": needed, "recent_bark": 0.2 * seed, "held": needed is not None,
                 "heard_as": heard_as}
        return {"teacher": "listener", "error": 0.0, "voice": voice, "seed": seed, "answers": 100,
                "silent": seed, "vowels": {"a": vowel}}

    rows = _summarise([run(1, "man", 10, "a"), run(2, "man", 30, "ae"), run(3, "man", None, None),
                       run(1, "child", 5, "a")], ["a"])
    man, child = rows
    assert (man["voice"], man["runs"], man["learned"], man["held"], man["identified"]) == ("man", 3, 2, 2, 1)
    assert man["median"] == 20.0 and man["answers_to_learn"] == [10, 30, None]
    assert man["recent_bark"] == 0.4 and man["silent_share"] == 6 / 300
    assert (child["runs"], child["learned"], child["median"]) == (1, 1, 5.0)

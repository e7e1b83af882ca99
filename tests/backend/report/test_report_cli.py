"""``babbler report``: output file, messages and exit codes."""

import numpy as np
import pytest

from babbler.cli import main
from babbler.store import TickRecord, open_store


def test_report_writes_the_page(db_path, tmp_path, capsys):
    path, robot = db_path
    output = tmp_path / "pages" / "report.html"
    assert main(["report", "--robot", str(robot), "-o", str(output), "--db", str(path)]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"wrote {output} (") and out.rstrip().endswith(f"for robot {robot}")
    page = output.read_text(encoding="utf-8")
    assert 'id="learning"' in page and 'id="trajectory"' in page and 'id="formants"' in page


def test_an_unknown_robot_is_one_line_and_exit_2(db_path, tmp_path, capsys):
    path, robot = db_path
    output = tmp_path / "report.html"
    assert main(["report", "--robot", str(robot + 41), "-o", str(output), "--db", str(path)]) == 2
    assert capsys.readouterr().err == f"babbler report: error: robot {robot + 41} does not exist\n"
    assert not output.exists()


def test_a_robot_without_utterances_is_exit_2(tmp_path, capsys):
    path = tmp_path / "quiet.sqlite3"
    with open_store(path, durability="rewards") as store:
        robot = store.create_robot("Quiet", "default", "child", {})
        session = store.start_session(robot, "stage2", {"vowels": ["a"]})
        store.record_tick(TickRecord(session, robot, 0, 0, True, np.zeros(725, np.float32), None, None, "stage2",
                                     None, None, 0.0))
    assert main(["report", "--robot", str(robot), "-o", str(tmp_path / "r.html"), "--db", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("babbler report: error: robot 1 has not uttered anything yet") and err.count("\n") == 1


def test_a_missing_database_or_a_directory_output_is_exit_2(db_path, tmp_path, capsys):
    path, robot = db_path
    missing = tmp_path / "missing.sqlite3"
    assert main(["report", "--robot", "1", "-o", str(tmp_path / "r.html"), "--db", str(missing)]) == 2
    assert capsys.readouterr().err == f"babbler report: error: no database at {missing}\n"
    assert not missing.exists()
    assert main(["report", "--robot", str(robot), "-o", str(tmp_path), "--db", str(path)]) == 2
    assert "is a directory" in capsys.readouterr().err


def test_robot_and_output_are_required(capsys):
    with pytest.raises(SystemExit) as raised:
        main(["report", "-o", "report.html"])
    assert raised.value.code == 2
    assert "--robot" in capsys.readouterr().err
    with pytest.raises(SystemExit) as raised:
        main(["report", "--robot", "1"])
    assert raised.value.code == 2

"""The CLI's exit codes and messages, as a user meets them."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from conftest import ROOT

from arms_bt.commands.cli import main

TASK = ROOT / "tasks" / "pick_place.task"
DATA = Path(__file__).resolve().parent / "data"


def test_version_and_help(capsys):
    assert main(["--version"]) == 0
    assert "arms-bt" in capsys.readouterr().out
    for cmd in ("check", "verify", "run"):
        assert main([cmd, "--help"]) == 0
        assert "--" in capsys.readouterr().out
    assert main(["verify"]) == 2  # missing FILE: argparse's usage error, exit 2


def test_check_clean_file():
    assert main(["check", str(TASK)]) == 0


@pytest.mark.parametrize(
    ("body", "line", "col", "code"),
    [
        ("task t {\n    beh power_grab(block)\n}\n", 3, 9, "E013"),  # unknown behaviour
        ("task t {\n    beh power_grasp(blok)\n}\n", 3, 21, "E011"),  # unknown object
        ("task t {\n    beh power_grasp(block) arm middle\n}\n", 3, 32, "E012"),  # unknown arm
        ("task t {\n    beh power_grasp(block\n}\n", 4, 1, "E001"),  # syntax error
    ],
)
def test_bad_file_is_located_and_exits_2(tmp_path, capsys, body, line, col, code):
    f = tmp_path / "bad.task"
    f.write_text('scene "tabletop"\n' + body)
    for cmd in (["check"], ["verify"], ["run"]):
        assert main([*cmd, str(f)]) == 2
        err = capsys.readouterr().err
        assert f"{f}:{line}:{col}:" in err
        assert code in err and "^" in err
        assert "Traceback" not in err


def test_check_json_lists_diagnostics(tmp_path, capsys):
    f = tmp_path / "bad.task"
    f.write_text('scene "tabletop"\ntask t {\n    beh power_grab(blok)\n}\n')
    assert main(["check", "--format", "json", str(f)]) == 2
    diags = json.loads(capsys.readouterr().out)
    assert [(d["code"], d["line"], d["column"]) for d in diags] == [("E013", 3, 9), ("E011", 3, 20)]


def test_several_tasks_need_a_choice(tmp_path, capsys):
    f = tmp_path / "two.task"
    f.write_text('scene "tabletop"\ntask a {\n    estimate\n}\ntask b {\n    estimate\n}\n')
    assert main(["check", str(f)]) == 0
    assert main(["verify", str(f)]) == 2
    err = capsys.readouterr().err
    assert "a, b" in err and "--task" in err


def test_unreachable_block_exits_1_with_counts(tmp_path, capsys):
    report = tmp_path / "r.json"
    assert main(["verify", str(DATA / "far_block.task"), "--report", str(report)]) == 1
    err = capsys.readouterr().err
    assert "power_grasp(block)" in err and "no IK" in err
    r = json.loads(report.read_text())
    assert r["status"] == "failure"
    assert r["failure"]["node"] == "pick_place/linked/power_grasp(block)"
    assert sum(r["failure"]["counts"].values()) == 16  # 8 grasps for each of the 2 arms


def test_verify_prints_arm_candidate_and_time(tmp_path, capsys):
    report = tmp_path / "r.json"
    assert main(["verify", str(TASK), "--seed", "1", "--report", str(report)]) == 0
    out = capsys.readouterr().out
    r = json.loads(report.read_text())
    b = r["behaviours"][0]  # whichever grasp ranks first on this machine: the line prints what the report holds
    assert f"{b['arm']} arm, candidate {b['candidate']}, planned in" in out
    assert r["status"] == "success" and r["seed"] == 1
    assert {"verify"} <= set(r["timings"])
    assert [b["behaviour"] for b in r["behaviours"]] == ["power_grasp", "place"]


def test_missing_file_is_bad_input(capsys):
    assert main(["verify", "no/such.task"]) == 2
    assert "no/such.task" in capsys.readouterr().err


def test_interrupt_holds_the_arms_and_reports(tmp_path, monkeypatch, capsys):
    from arms_bt.executive import worlds

    def interrupted(self, arm, actuator, value, duration):
        raise KeyboardInterrupt
        yield  # a generator, like the real hand action

    monkeypatch.setattr(worlds.PhysicalWorld, "hand", interrupted)
    report = tmp_path / "r.json"
    assert main(["run", str(TASK), "--report", str(report)]) == 130
    assert "interrupted" in capsys.readouterr().err
    r = json.loads(report.read_text())
    assert r["status"] == "interrupted"
    assert r["events"] and "execute" in r["timings"]
    assert r["behaviours"][0]["behaviour"] == "power_grasp"


def test_internal_error_is_one_line(monkeypatch, capsys):
    from arms_bt import session

    def broken(*args, **kwargs):
        raise ZeroDivisionError("division by zero\nsecond line")

    monkeypatch.setattr(session, "load_task", broken)
    assert main(["verify", str(TASK)]) == 3
    err = capsys.readouterr().err
    assert err.strip() == "arms-bt: internal error: ZeroDivisionError: division by zero"


def test_far_left_block_only_the_left_arm_reaches(tmp_path, capsys):
    seed, scene = "8", str(DATA / "scenes" / "left_block.xml")  # the block at y 0.66-0.68, beyond the right arm's reach
    report = tmp_path / "r.json"
    assert main(["verify", str(TASK), "--scene", scene, "--seed", seed, "--report", str(report)]) == 0
    assert {b["arm"] for b in json.loads(report.read_text())["behaviours"]} == {"left"}
    forced = tmp_path / "right.task"
    forced.write_text('scene "tabletop"\ntask t {\n    linked {\n        beh power_grasp(block) arm right\n'
                      '        beh place(block, tray)\n    }\n}\n')
    assert main(["verify", str(forced), "--scene", scene, "--seed", seed, "--report", str(report)]) == 1
    failure = json.loads(report.read_text())["failure"]
    assert failure["node"] == "t/linked/power_grasp(block) arm right"
    assert failure["tried"] == sum(failure["counts"].values()) == 8
    assert all(k.startswith(("no IK", "in collision with")) for k in failure["counts"])


@pytest.mark.parametrize("args", [["--noise", "-0.1"], ["--seed", "-1"], ["--seed", "two"], ["--report", "/no/such/dir/r.json"],
                                  ["--noise", "inf"], ["--noise", "nan"], ["--noise", "0.5"], ["--seed", str(2**63)],
                                  ["--report", str(TASK)]])
def test_bad_options_are_bad_input(args, capsys):
    assert main(["verify", str(TASK), *args]) == 2
    err = capsys.readouterr().err
    assert "arms-bt" in err and "Traceback" not in err


def test_the_largest_seed_runs_and_reports_and_recording_must_differ(tmp_path, capsys):
    report = tmp_path / "r.json"
    assert main(["verify", str(TASK), "--seed", str(2**63 - 1), "--report", str(report)]) == 0
    assert json.loads(report.read_text())["seed"] == 2**63 - 1
    assert main(["verify", str(TASK), "--report", str(report), "--rerun", str(report)]) == 2
    assert "same file" in capsys.readouterr().err
    assert [p.name for p in tmp_path.iterdir()] == ["r.json"]  # the report's temporary file is gone


def test_a_behaviour_with_no_set_for_its_object_is_refused_before_any_work(tmp_path, capsys):
    f = tmp_path / "pinch.task"
    f.write_text('scene "tabletop"\ntask t {\n    beh pinch_grasp(block)\n}\n')
    assert main(["check", str(f)]) == 2  # the language knows the behaviour, and that the block has no pinch set
    assert main(["verify", str(f)]) == 2
    err = capsys.readouterr().err
    assert "error[E060]" in err and "pinch_grasp(block)" in err


FIVE_MISTAKES = '''scene "tabletop"

task t {
    beh power_grab(block)
    beh place(blok, tray) arm middle
    seq { }
    beh power_grasp(block) with timeout=5
}
'''
FIVE_EXPECTED = [("E013", 4, 9), ("E011", 5, 15), ("E012", 5, 31), ("E040", 6, 5), ("E032", 7, 33)]


def test_five_mistakes_five_located_diagnostics_in_text_and_json(tmp_path, capsys):
    f = tmp_path / "five.task"
    f.write_text(FIVE_MISTAKES)
    assert main(["check", str(f)]) == 2
    text = capsys.readouterr().err
    assert [line.split(":")[1:3] for line in text.splitlines() if line.startswith(str(f))] == [
        [str(line), str(col)] for _, line, col in FIVE_EXPECTED]
    assert text.count("^") >= 5
    assert main(["check", "--format", "json", str(f)]) == 2
    diags = json.loads(capsys.readouterr().out)
    assert [(d["code"], d["line"], d["column"]) for d in diags] == FIVE_EXPECTED
    assert all(d["path"] == str(f) and d["end_column"] > d["column"] for d in diags)


def test_check_prints_fifty_errors_of_a_file_and_counts_the_rest(tmp_path, capsys):
    f = tmp_path / "many.task"
    f.write_text('scene "tabletop"\ntask t {\n' + "".join(f"    beh power_grasp(blok{i})\n" for i in range(60)) + "}\n")
    assert main(["check", str(f)]) == 2
    err = capsys.readouterr().err
    assert err.count("error[E011]") == 50 and f"{f}: and 10 more error(s) not shown" in err
    assert main(["check", str(f), "--format", "json"]) == 2
    assert len(json.loads(capsys.readouterr().out)) == 60  # the machine-readable list keeps them all


def test_a_task_file_over_ten_mebibytes_is_refused_before_it_is_read(tmp_path, capsys):
    f = tmp_path / "huge.task"
    with f.open("wb") as out:
        out.truncate(10 * 1024 * 1024 + 1)  # sparse: no 10 MiB written to disk
    assert main(["check", str(f)]) == 2
    assert "at most 10,485,760 bytes" in capsys.readouterr().err
    assert main(["verify", str(f)]) == 2


def test_a_capped_set_says_how_many_candidates_max_candidates_left_untried(tmp_path, capsys):
    capped = tmp_path / "capped.task"
    capped.write_text((DATA / "far_block.task").read_text().replace("beh power_grasp(block)",
                                                                     "beh power_grasp(block) with max_candidates=3")
                      .replace('"scenes/far_block.xml"', f'"{DATA / "scenes" / "far_block.xml"}"'))
    report = tmp_path / "r.json"
    assert main(["verify", str(capped), "--report", str(report)]) == 1
    f = json.loads(report.read_text())["failure"]
    assert f["tried"] == 6  # 3 for each arm
    assert f["message"].endswith("; 3 of 8 candidates tried (max_candidates=3)")
    assert "3 of 8 candidates tried (max_candidates=3)" in capsys.readouterr().err

"""``arms-bt explain REPORT.json``: the story of real reports, made by sessions run in this process."""

from __future__ import annotations

import json
import shlex
from pathlib import Path

import pytest
from conftest import DATA, TASKS, run_task

from arms_bt.commands.cli import _parser, main
from arms_bt.observe.story import check_shape, story

REGRASP = TASKS / "regrasp.task"
PICK_PLACE = TASKS / "pick_place.task"
DROP = "open:all@before=place(block, tray)/MOVE ARM USING PLAN+0.5"


def _right_only(folder: Path) -> Path:
    """tasks/regrasp.task without its other_hand route: at seed 8 every route left fails."""
    text = REGRASP.read_text(encoding="utf-8")
    start = text.index("        route other_hand {")
    end = text.index("    } with timeout")
    path = folder / "right_only.task"
    path.write_text(text[:start] + text[end:], encoding="utf-8")
    return path


def _explain(capsys, path: Path, *extra: str) -> list[str]:
    assert main(["explain", str(path), *extra]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""
    return captured.out.splitlines()


def _counts_text(failure: dict) -> str:
    return f"{failure['tried']} candidates: " + ", ".join(f"{n} {k}" for k, n in failure["counts"].items())


LEFT_BLOCK = DATA / "scenes" / "left_block.xml"  # the block where only the left arm reaches it, on any CPU


@pytest.fixture(scope="module")
def regrasp8(tmp_path_factory) -> tuple[Path, dict]:
    path = tmp_path_factory.mktemp("explain") / "regrasp8.json"
    run_task(REGRASP, 8, command="verify", noise=0.0, scene=LEFT_BLOCK).report.write(path)
    return path, json.loads(path.read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def failing(tmp_path_factory) -> tuple[Path, dict]:
    folder = tmp_path_factory.mktemp("explain")
    path = folder / "failing.json"
    run_task(_right_only(folder), 8, command="verify", noise=0.0, scene=LEFT_BLOCK).report.write(path)
    return path, json.loads(path.read_text(encoding="utf-8"))


def test_failure_names_the_reports_node_and_counts(failing, capsys):
    path, report = failing
    f = report["failure"]
    assert report["status"] == "failure" and f["counts"]
    lines = _explain(capsys, path)
    assert lines[0].startswith("regrasp (verify, seed 8, noise 0): failure: ")
    assert lines[0].endswith(f"arms-bt: verification failed at {f['node']}: {f['message']}")
    assert lines[1].strip() == _counts_text(f)
    partners = [k.removeprefix("in collision with ") for k in f["counts"] if k.startswith("in collision with ")]
    assert all(f"{f['counts']['in collision with ' + p]} with {p}" in lines[2] for p in partners)
    for o in report["route_outcomes"]:
        assert f"    {o['route']}: failed at {o['failure']['node']}" in lines
    assert "planned: no behaviour (verification found no complete plan)" in lines
    assert len(lines) <= 40


def test_headline_is_the_line_that_verify_printed(tmp_path, capsys):
    task, path = _right_only(tmp_path), tmp_path / "r.json"
    assert main(["verify", str(task), "--seed", "8", "--report", str(path)]) == 1
    printed = capsys.readouterr().err.splitlines()[0]
    assert printed.startswith("arms-bt: verification failed at ")
    assert _explain(capsys, path)[0].endswith(": failure: " + printed)


def test_each_route_of_regrasp_seed_8_with_its_outcome(regrasp8, capsys):
    path, report = regrasp8
    lines = _explain(capsys, path)
    assert lines[0] == "regrasp (verify, seed 8, noise 0): success"
    outcomes = report["route_outcomes"]
    assert [o["status"] for o in outcomes] == ["failed", "failed", "chosen"]
    assert "  regrasp/choose:" in lines
    for o in outcomes:
        if o["status"] == "chosen":
            assert f"    {o['route']}: chosen" in lines
        else:
            f = o["failure"]
            at = lines.index(f"    {o['route']}: failed at {f['node']}")
            assert lines[at + 1] == f"      why: {f['message']}"
            assert lines[at + 2] == f"      {_counts_text(f)}"
    for b in report["behaviours"]:
        assert any(line.startswith(f"  {b['node']}: {b['arm']} arm, candidate {b['candidate']}") for line in lines)


def test_a_drop_with_recovery_off_names_the_lost_grasp_and_its_node(tmp_path, capsys):
    path = tmp_path / "drop.json"
    session = run_task(PICK_PLACE, 0, DROP, noise=0.0, recovery=False)
    session.report.write(path)
    f = session.report.failure
    assert f is not None and f["reason"] == "lost grasp"
    lines = _explain(capsys, path)
    assert lines[0].endswith(f"arms-bt: execution failed at {f['node']}: {f['message']}")
    assert "lost grasp of block" in lines[0] and f["node"] == "pick_place/linked/place(block, tray)"
    place = session.report.behaviours[-1]
    assert f"  {f['node']}: {place['arm']} arm, candidate {place['candidate']}; failed here" in lines
    assert any("perturbed: " in line and DROP in line for line in lines)
    assert any(line.startswith("  final check failed: ") for line in lines)
    command = next(line for line in lines if line.startswith("  record it: "))
    args = _parser().parse_args(shlex.split(command.removeprefix("  record it: "))[1:])
    assert [p.text for p in args.perturb] == [DROP] and (args.command, args.seed, args.task) == ("run", 0, "pick_place")
    assert (args.recovery, args.monitor) == ("off", "on")  # the report records the request's options


def test_the_rerun_command_repeats_the_job(regrasp8, capsys):
    path, report = regrasp8
    lines = _explain(capsys, path)
    command = next(line for line in lines if line.startswith("  record it: ")).removeprefix("  record it: ")
    words = shlex.split(command)
    assert words[:2] == ["arms-bt", "verify"]
    args = _parser().parse_args(words[1:])
    assert (args.task, args.seed, args.noise, str(args.file)) == ("regrasp", 8, 0.0, report["file"])
    assert args.rerun == Path("regrasp-seed8.rrd") and "  then open it: rerun regrasp-seed8.rrd" in lines
    opened = _explain(capsys, path, "--rerun", "mine.rrd")
    assert "  open it: rerun mine.rrd" in opened and not any("record it" in line for line in opened)


def test_every_status_tells_a_story():
    base = {"task": "t", "file": "t.task", "command": "run", "seed": 3, "noise": 0.01}
    assert story(check_shape({**base, "status": "error", "error": "bad scene"}))[0] == "t (run, seed 3, noise 0.01): error: arms-bt: bad scene"
    assert story(check_shape({**base, "status": "interrupted", "phase": "execution"}))[0].endswith("interrupted in phase execution")
    final = {**base, "status": "failure", "phase": "execution",
             "failure": {"node": "t/place", "reason": "not on the surface", "message": "final check: block is not on tray"},
             "final_check": [{"node": "t/place", "ok": False, "message": "block is not on tray"}]}
    lines = story(check_shape(final))
    assert lines[0].endswith(": failure: arms-bt: final check: block is not on tray")
    assert "  final check failed: t/place: block is not on tray" in lines


@pytest.mark.parametrize(
    ("name", "content", "says"),
    [
        ("missing.json", None, "cannot read the report"),
        ("bad.json", b"{not json", "not a JSON report"),
        ("binary.json", b"\xff\xfe\x00garbage", "not a JSON report"),
        ("list.json", b"[1, 2, 3]", "not an arms-bt report"),
        ("other.json", b'{"name": "x", "version": 1}', "not an arms-bt report"),
        ("wrong.json", b'{"task": "t", "file": "f", "command": "run", "seed": 1, "noise": 0, "status": "failure", '
                       b'"behaviours": [1]}', "not an arms-bt report"),
    ],
)
def test_bad_input_exits_2_with_one_line(tmp_path, capsys, name, content, says):
    path = tmp_path / name
    if content is not None:
        path.write_bytes(content)
    assert main(["explain", str(path)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    err = captured.err.splitlines()
    assert len(err) == 1 and err[0].startswith(f"arms-bt: {path}") and says in err[0]
    assert "Traceback" not in captured.err

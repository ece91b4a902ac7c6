"""arms-bt eval: rows equal separate `arms-bt run`s, workers independent of earlier jobs, Ray, resume, crashes."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT

from arms_bt.commands.cli import main
from arms_bt.evaluation.evaluate import evaluate
from arms_bt.evaluation.jobs import make_jobs, parse_noises, parse_seeds
from arms_bt.evaluation.pool import LocalPool
from arms_bt.evaluation.runner import VOLATILE_FIELDS, comparable_row, report_fields
from arms_bt.evaluation.store import RESULTS, ResultStore
from arms_bt.evaluation.summary import wilson

PICK_PLACE = ROOT / "tasks" / "pick_place.task"
NOISE = 0.003
SEEDS = (3, 7)


def _cli(*args: str, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "arms_bt", *args], capture_output=True, text=True, cwd=ROOT, **kwargs)


def _fresh_run(seed: int, tmp: Path) -> tuple[dict, list[int]]:
    """`arms-bt run --report` of one seed in a fresh interpreter: its report and [IK solves, validity checks]."""
    out = tmp / f"run{seed}.json"
    code = ("import json,sys; from arms_bt.commands.cli import main; from arms_bt.evaluation import runner; "
            "runner._install_counters(); c = runner._Counters.active = runner._Counters(); rc = main(sys.argv[1:]); "
            "print(json.dumps([c.ik_solves, c.validity_checks])); sys.exit(rc)")
    args = ["run", str(PICK_PLACE), "--seed", str(seed), "--noise", str(NOISE), "--report", str(out)]
    p = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, cwd=ROOT)
    assert p.returncode in (0, 1), p.stderr
    return json.loads(out.read_text()), json.loads(p.stdout.splitlines()[-1])


def _without_times(fields: dict) -> dict:
    return {k: v for k, v in fields.items() if k not in VOLATILE_FIELDS}


def _matches_fresh_run(row: dict, fresh: tuple[dict, list[int]]) -> None:
    report, counts = fresh
    expected = _without_times(report_fields(report))
    assert {k: row[k] for k in expected} == expected, row["seed"]
    assert [row["ik_solves"], row["validity_checks"]] == counts, row["seed"]
    assert row["status"] == report["status"] and row["error"] is None


@pytest.fixture(scope="module")
def fresh(tmp_path_factory):
    """For each seed, `arms-bt run --report` in a fresh process."""
    tmp = tmp_path_factory.mktemp("fresh")
    with ThreadPoolExecutor(2) as ex:
        runs = {s: ex.submit(_fresh_run, s, tmp) for s in SEEDS}
        return {s: runs[s].result() for s in SEEDS}


@pytest.fixture(scope="module")
def local_eval(tmp_path_factory):
    out = tmp_path_factory.mktemp("eval")
    p = _cli("eval", str(PICK_PLACE.relative_to(ROOT)), "--seeds", ",".join(map(str, SEEDS)), "--noise", str(NOISE),
             "--workers", "2", "--out", str(out))
    assert p.returncode == 0, p.stderr
    rows = [json.loads(line) for line in (out / RESULTS).read_text().splitlines()]
    return out, {r["seed"]: r for r in rows}, p


def test_eval_rows_equal_separate_arms_bt_run_reports_timings_aside(local_eval, fresh):
    out, rows, p = local_eval
    assert sorted(rows) == list(SEEDS)
    for seed in SEEDS:
        row = rows[seed]
        assert (row["task"], row["seed"], row["noise"], row["perturbation"]) == ("pick_place", seed, NOISE, None)
        _matches_fresh_run(row, fresh[seed])
        assert row["ik_solves"] > 0 and row["validity_checks"] > 0
    for name in ("results.parquet", "summary.md", "success_vs_noise.png", "verify_times.png", "failure_reasons.png"):
        assert (out / name).stat().st_size > 0, name
    ok = sum(r["status"] == "success" for r in rows.values())
    low, high = wilson(ok, len(SEEDS))
    assert f"| {ok} | {ok / len(SEEDS):.1%} | {low:.1%} – {high:.1%} |" in (out / "summary.md").read_text()
    assert "# arms-bt eval: 2 of 2 jobs finished" in p.stdout


def test_parquet_copy_holds_every_row(local_eval):
    import pyarrow.parquet as pq

    out, rows, _ = local_eval
    table = pq.read_table(out / "results.parquet").to_pylist()
    assert sorted(r["seed"] for r in table) == list(SEEDS)
    for r in table:
        assert json.loads(r["routes"]) == rows[r["seed"]]["routes"]
        assert r["status"] == rows[r["seed"]]["status"]


def test_one_worker_running_seeds_3_7_3_gives_the_rows_of_fresh_processes(fresh):
    job = {s: make_jobs([PICK_PLACE], None, [s], [NOISE])[0] for s in SEEDS}
    rows: list[dict] = []
    LocalPool(1, job_timeout=60).run([job[3], job[7], job[3]], rows.append)
    assert [r["seed"] for r in rows] == [3, 7, 3]
    assert len({r["worker"] for r in rows}) == 1  # one long-lived worker ran all three
    for r in rows:
        _matches_fresh_run(r, fresh[r["seed"]])
    assert comparable_row(rows[0]) == comparable_row(rows[2])


def test_seed_planning_reseeds_ompl_after_other_queries(scene):
    """OMPL's setSeed after generators exist still re-seeds the seed generator: the next query plans as if fresh."""
    from arms_bt.planning.collision import ArmCollisionChecker
    from arms_bt.planning.joint_planner import JointPlanner, seed_planning

    qpos = scene.model.qpos0.copy()
    for a in scene.arms.values():
        qpos[a.qpos_adr] = scene.home
    arm = scene.arms["left"]
    checker = ArmCollisionChecker(scene, "left", qpos)
    rng = np.random.default_rng(5)
    goals = [q for q in rng.uniform(arm.lower, arm.upper, (60, 7)) if checker.valid(q)][:4]
    planner = JointPlanner(arm.lower, arm.upper)

    def plan(goal):
        return planner.plan(checker.valid, scene.home, goal, simplify=False)

    seed_planning(5)
    first = plan(goals[0])
    for g in goals[1:]:
        plan(g)
    again_unseeded = plan(goals[0])
    seed_planning(5)
    again = plan(goals[0])
    assert first.solved and again.solved
    assert np.array_equal(first.path, again.path) and first.checks == again.checks
    assert not np.array_equal(first.path, again_unseeded.path)  # the query draws random samples: seeding matters


@pytest.mark.slow
def test_ray_backend_gives_the_rows_of_the_local_pool(local_eval, tmp_path):
    ray = pytest.importorskip("ray")
    _, local_rows, _ = local_eval
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, configure_logging=False)
    try:
        jobs = make_jobs([PICK_PLACE.relative_to(ROOT)], None, list(SEEDS), [NOISE])
        outcome = evaluate(jobs, tmp_path, backend="ray", progress=False)
    finally:
        ray.shutdown()
    assert not outcome.interrupted and outcome.ran == len(SEEDS)
    assert [comparable_row(r) for r in outcome.rows] == [comparable_row(local_rows[s]) for s in SEEDS]


@pytest.mark.slow
def test_sigint_then_the_same_command_runs_only_the_remaining_jobs(tmp_path):
    out = tmp_path / "out"
    args = ["eval", str(PICK_PLACE), "--seeds", "0-5", "--noise", str(NOISE), "--workers", "1", "--out", str(out)]
    cmd = [sys.executable, "-m", "arms_bt", *args]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    results = out / RESULTS
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and (not results.exists() or results.read_text().count("\n") < 2):
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGINT)  # as Ctrl-C on a terminal: the whole process group
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "interrupted" in err
    before = results.read_text()
    done = before.count("\n")
    assert 2 <= done < 6
    assert "of 6 jobs interrupted" in (out / "summary.md").read_text()

    p = _cli(*args)
    assert p.returncode == 0, p.stderr
    assert f"{6 - done} job(s) to run, {done} already done" in p.stderr
    after = results.read_text()
    assert after.startswith(before)  # the rows of the first run are kept as they were
    rows = [json.loads(line) for line in after.splitlines()]
    assert sorted(r["seed"] for r in rows) == list(range(6)) and len({r["key"] for r in rows}) == 6


def _crash_or_hang(job) -> None:
    """Test hook, run in the worker before a job: seed 5 segfaults its worker, seed 6 hangs it."""
    if job.seed == 5:
        os.kill(os.getpid(), signal.SIGSEGV)
    if job.seed == 6:
        time.sleep(600)


@pytest.mark.slow
def test_a_job_that_segfaults_or_hangs_its_worker_is_an_error_and_the_eval_goes_on(tmp_path):
    jobs = make_jobs([PICK_PLACE], None, [5, 6, 3], [NOISE])
    outcome = evaluate(jobs, tmp_path, workers=1, job_timeout=4, before_job=_crash_or_hang, progress=False)
    rows = {r["seed"]: r for r in outcome.rows}
    assert not outcome.interrupted and sorted(rows) == [3, 5, 6]
    assert rows[5]["status"] == "error" and "SIGSEGV" in rows[5]["error"]
    assert rows[6]["status"] == "error" and "timed out after 4 s" in rows[6]["error"]
    assert rows[3]["status"] == "success"  # run by a new worker
    summary = (tmp_path / "summary.md").read_text()
    assert "| 3 | 1 | 33.3% |" in summary and "error: worker killed by SIGSEGV" in summary and "--seed 5" in summary


# Input and pieces


def test_seed_and_noise_lists_parse_in_order_without_repeats():
    assert parse_seeds("0-3,7,3,10-11") == [0, 1, 2, 3, 7, 10, 11]
    assert parse_noises("0,0.003,0.01,0") == [0.0, 0.003, 0.01]


@pytest.mark.parametrize(("args", "message"), [
    (["--seeds", "5-2"], "--seeds: '5-2' must be N or A-B"),
    (["--seeds", "a"], "--seeds: not a seed"),
    (["--seeds", "0", "--noise", "-1"], "--noise: must be 0 or more"),
    (["--seeds", "0", "--workers", "0"], "--workers must be 1 or more"),
    (["--seeds", "0", "--task", "nope"], "has no task 'nope'"),
    (["--seeds", "0", "--ray-address", "auto"], "--ray-address needs --backend ray"),
    (["--seeds", "0", "--timeout", "0"], "--timeout must be more than 0"),
])
def test_bad_eval_input_is_one_located_line_and_exit_2(args, message, tmp_path, capsys):
    assert main(["eval", str(PICK_PLACE), "--out", str(tmp_path / "o"), *args]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_eval_of_a_missing_file_exits_2(tmp_path, capsys):
    assert main(["eval", str(tmp_path / "missing.task"), "--seeds", "0", "--out", str(tmp_path / "o")]) == 2
    assert "missing.task: no such file" in capsys.readouterr().err


def test_wilson_interval_matches_known_values():
    low, high = wilson(0, 10)
    assert low == 0.0 and high == pytest.approx(0.2775, abs=1e-4)
    low, high = wilson(8, 10)
    assert (low, high) == (pytest.approx(0.4902, abs=1e-4), pytest.approx(0.9433, abs=1e-4))
    assert wilson(0, 0) == (0.0, 1.0)
    for n in (1, 6, 10, 100, 1000):  # exact at the ends, the rate always inside
        assert wilson(n, n)[1] == 1.0 and wilson(0, n)[0] == 0.0
        assert all(lo <= k / n <= hi for k in range(n + 1) for lo, hi in [wilson(k, n)])


def test_store_drops_a_torn_last_line_and_keeps_the_rest(tmp_path):
    good = {"key": "a", "seed": 1}
    (tmp_path / RESULTS).write_text(json.dumps(good) + "\n" + '{"key": "b", "se')
    store = ResultStore(tmp_path)
    assert list(store.rows) == ["a"]
    store.append({"key": "c", "seed": 2})
    store.close()
    lines = (tmp_path / RESULTS).read_text().splitlines()
    assert [json.loads(line)["key"] for line in lines] == ["a", "c"]


def test_eval_into_a_file_instead_of_a_folder_exits_2(tmp_path, capsys):
    out = tmp_path / "results.txt"
    out.write_text("")
    assert main(["eval", str(PICK_PLACE), "--seeds", "0", "--out", str(out)]) == 2
    assert "results.txt: not a folder" in capsys.readouterr().err


def test_a_second_eval_on_the_same_folder_exits_5_at_once_and_a_read_only_folder_is_refused(tmp_path):
    from arms_bt.commands.cli import main
    from arms_bt.evaluation.store import RESULTS
    from arms_bt.observe.outputs import OutputLock

    out = tmp_path / "out"
    out.mkdir()
    task = str(Path(__file__).resolve().parents[1] / "tasks" / "pick_place.task")
    with OutputLock([out / RESULTS]):  # as a first eval running on it holds it
        assert main(["eval", task, "--seeds", "0", "--out", str(out)]) == 5
    assert not (out / RESULTS).exists()
    locked = tmp_path / "ro"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        if os.access(locked, os.W_OK):  # root writes anywhere: nothing to refuse
            return
        assert main(["eval", task, "--seeds", "0", "--out", str(locked)]) == 2
    finally:
        locked.chmod(0o700)

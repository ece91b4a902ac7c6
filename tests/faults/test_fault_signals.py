"""Signals at seeded instants of a real run: exit status, a report that agrees, a recording rerun accepts.

CI runs 8 instants (every phase, SIGINT and SIGTERM, execution with and
without --realtime); ``ARMS_BT_FAULTS=30`` runs 30 (or any other number).
"""

from __future__ import annotations

import os
import signal
import time
from concurrent.futures import ThreadPoolExecutor

import pytest
from faults_support import PHASES, STATUS_OF_EXIT, TASK, Instant, instants, launch, read_report, rrd_last_time, rrd_verify, signal_run, wait_for_phase

N_INSTANTS = max(8, int(os.environ.get("ARMS_BT_FAULTS", "8")))


def _check(instant: Instant, tmp) -> str | None:
    """What went wrong at this instant, or None."""
    out = signal_run(tmp, instant)
    want = 128 + instant.signum
    r = out.report
    if out.returncode != want:
        return f"{instant}: exit {out.returncode}, not {want}; {out.stderr.strip()[-300:]}"
    if r is None:
        return f"{instant}: no whole report"
    if r["status"] != STATUS_OF_EXIT[out.returncode]:
        return f"{instant}: the report says {r['status']} for exit {out.returncode}"
    if PHASES.index(r["phase"]) < PHASES.index(instant.phase):
        return f"{instant}: the report's phase {r['phase']} is before {instant.phase}"
    if "Traceback" in out.stderr:
        return f"{instant}: a traceback: {out.stderr[-300:]}"
    verified = rrd_verify(tmp / "r.rrd")
    if verified.returncode != 0:
        return f"{instant}: rerun rrd verify: {verified.stderr.strip()[-200:]}"
    return None


@pytest.mark.slow
def test_seeded_signal_instants_exit_128_plus_signal_with_an_agreeing_report_and_a_verified_recording(tmp_path):
    cases = instants(N_INSTANTS)
    assert {c.phase for c in cases} == set(PHASES) and {c.signum for c in cases} == {signal.SIGINT, signal.SIGTERM}
    folders = [tmp_path / f"i{k}" for k in range(len(cases))]
    for f in folders:
        f.mkdir()
    with ThreadPoolExecutor(max_workers=2) as pool:
        problems = [p for p in pool.map(_check, cases, folders) if p is not None]
    assert not problems, f"{len(problems)} of {len(cases)} instants wrong:\n" + "\n".join(problems)


def test_a_second_signal_during_clean_up_ends_the_process_within_a_second(tmp_path):
    """SIGINT 1 s into real-time execution, then SIGTERM 10 ms later: out within a second, status 130, report agreeing."""
    out = signal_run(tmp_path, Instant("execution", 1.0, signal.SIGINT, realtime=True), second=(signal.SIGTERM, 0.01))
    assert out.returncode == 130  # the first signal's status
    assert out.exited_after < 1.0
    assert out.report is not None and out.report["status"] == "interrupted"


def test_interrupted_execution_reports_what_ran_and_terminates_each_running_node_once(tmp_path):
    out = signal_run(tmp_path, Instant("execution", 1.5, signal.SIGINT, realtime=True))
    assert out.returncode == 130
    r = out.report
    assert r is not None and r["status"] == "interrupted" and r["phase"] == "execution"
    assert r["behaviours"] and "execute" in r["timings"] and r["simulated_time"] > 0.4
    stopped = [e for e in r["events"] if e["message"] == "INVALID: interrupted while running"]
    assert stopped and len({e["node"] for e in stopped}) == len(stopped)  # each running node terminated once
    assert "interrupted (SIGINT) in phase execution; the arms hold" in out.stderr
    assert rrd_verify(tmp_path / "r.rrd").returncode == 0


def test_sigkill_leaves_a_recording_readable_to_within_a_second_of_the_kill(tmp_path):
    report, rrd = tmp_path / "r.json", tmp_path / "r.rrd"
    proc = launch(["run", str(TASK), "--realtime", "--report", str(report), "--rerun", str(rrd)], tmp_path)
    assert wait_for_phase(proc, report, "execution") == "execution"
    time.sleep(2.0)
    proc.kill()
    proc.communicate(timeout=30)
    simulated_at_kill = 0.4 + 2.0  # settling, then execution paced at real time
    assert rrd_last_time(rrd) >= simulated_at_kill - 1.0
    r = read_report(report)
    assert r is not None and r["status"] == "interrupted" and r["phase"] == "execution"  # never "success"

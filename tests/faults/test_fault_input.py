"""Hostile input and options through the real CLI: escaped output, bounded cost, clear errors, strict reports."""

from __future__ import annotations

import subprocess
import sys
import time

import pytest
from conftest import ROOT
from faults_support import TASK, cli, read_report

sys.path.insert(0, str(ROOT / "tools"))

from bench_faults import base64_text  # noqa: E402


def arms_bt(*args: str) -> subprocess.CompletedProcess[bytes]:
    return subprocess.run([*cli(), *args], capture_output=True, timeout=120)


def _raw_controls(data: bytes) -> set[int]:
    return {b for b in data if b < 32 and b not in (9, 10)} | ({0x1b} & set(data))


def test_nul_escape_and_undecodable_bytes_are_shown_escaped_never_raw(tmp_path):
    nul = tmp_path / "nul.task"
    nul.write_bytes(b'scene "tabletop"\ntask t {\n  beh power_grasp(bl\x00ock\x1b[31m)\n}\n')
    utf16 = tmp_path / "utf16.task"
    utf16.write_bytes('scene "tabletop"\n'.encode("utf-16"))
    for f in (nul, utf16):
        done = arms_bt("check", str(f))
        assert done.returncode == 2
        assert not _raw_controls(done.stderr), done.stderr
    assert b"\\x00" in arms_bt("check", str(nul)).stderr
    assert b"\\xff\\xfe" in arms_bt("check", str(utf16)).stderr  # the bytes themselves, escaped


def test_five_megabytes_of_base64_are_refused_quickly_with_few_lines(tmp_path):
    f = tmp_path / "garbage.task"
    f.write_bytes(base64_text())
    start = time.monotonic()
    done = arms_bt("check", str(f))
    took = time.monotonic() - start
    assert done.returncode == 2 and b"Traceback" not in done.stderr
    assert b"parsing gave up" in done.stderr and len(done.stderr.splitlines()) < 400
    assert took < 20  # a guard against the unbounded recovery of before (minutes); tools/bench_faults.py measures


@pytest.mark.parametrize(("args", "says"), [
    (["--seed", "18446744073709551615"], "less than"), (["--seed", "-1"], "0 or more"),
    (["--noise", "inf"], "at most 0.05"), (["--noise", "nan"], "at most 0.05"), (["--noise", "0.5"], "at most 0.05"),
])
def test_out_of_range_options_exit_2_with_a_one_line_reason(args, says):
    done = arms_bt("verify", str(TASK), *args)
    assert done.returncode == 2 and says.encode() in done.stderr and b"Traceback" not in done.stderr


FAR_BLOCK = ROOT / "tests" / "data" / "far_block.task"  # the block out of both arms' reach: it fails at any noise


@pytest.mark.parametrize(("noise", "noted"), [("0.05", True), ("0.005", False)])
def test_a_failure_under_large_noise_says_the_noise_may_be_the_cause(tmp_path, noise, noted):
    report = tmp_path / "r.json"
    done = arms_bt("verify", str(FAR_BLOCK), "--noise", noise, "--seed", "2", "--report", str(report))
    assert done.returncode == 1
    assert (b"the noise may be the cause" in done.stderr) is noted  # said from 1 cm of noise up, not below
    r = read_report(report)  # strict JSON: no NaN, no Infinity
    assert r is not None and r["status"] == "failure" and r["noise"] == float(noise)


def test_a_file_with_errors_leaves_a_report_that_says_error_with_exit_2(tmp_path):
    bad = tmp_path / "bad.task"
    bad.write_text('scene "tabletop"\ntask t {\n    beh power_grasp(blok)\n}\n')
    report = tmp_path / "r.json"
    done = arms_bt("verify", str(bad), "--report", str(report))
    assert done.returncode == 2 and b"unknown object" in done.stderr
    r = read_report(report)
    assert r is not None and r["status"] == "error" and "1 error" in r["error"]

"""observe/outputs.py: output checks, locks and whole-file writes, in-process."""

from __future__ import annotations

import os
import stat

import pytest

from arms_bt.errors import InputError, OutputBusy
from arms_bt.observe.outputs import OutputLock, check_outputs, write_atomic


def test_check_outputs_follows_symlinks_and_skips_absent_options(tmp_path):
    (tmp_path / "link").symlink_to(tmp_path / "real.json")
    assert check_outputs([("--report", tmp_path / "link"), ("--rerun", None)]) == [tmp_path / "real.json"]


def test_check_outputs_names_the_option_and_the_reason(tmp_path):
    with pytest.raises(InputError, match=r"--rerun .* is a folder"):
        check_outputs([("--rerun", tmp_path)])
    with pytest.raises(InputError, match="the folder .* does not exist"):
        check_outputs([("--report", tmp_path / "no" / "r.json")])
    task = tmp_path / "t.task"
    task.write_text("x")
    with pytest.raises(InputError, match="is the input file"):
        check_outputs([("--report", task)], inputs=[task])
    with pytest.raises(InputError, match="--report and --rerun name the same file"):
        check_outputs([("--report", tmp_path / "a"), ("--rerun", tmp_path / "a")])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.task"]  # the probes left nothing behind


def test_a_lock_is_exclusive_until_released_and_leaves_no_file(tmp_path):
    target = tmp_path / "r.json"
    with OutputLock([target]):
        with pytest.raises(OutputBusy, match=f"pid {os.getpid()}"):
            OutputLock([target]).__enter__()
    with OutputLock([target]):
        pass
    assert list(tmp_path.iterdir()) == []


def test_write_atomic_keeps_an_existing_files_mode_and_writes_through_a_link(tmp_path):
    real = tmp_path / "real"
    real.write_bytes(b"old")
    real.chmod(0o640)
    (tmp_path / "link").symlink_to(real)
    write_atomic(tmp_path / "link", b"new")
    assert real.read_bytes() == b"new" and stat.S_IMODE(real.stat().st_mode) == 0o640
    assert (tmp_path / "link").is_symlink() and sorted(p.name for p in tmp_path.iterdir()) == ["link", "real"]

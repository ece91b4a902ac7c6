"""interrupts.py: a first signal raised at once or after a deferred section, exit statuses, in-process."""

from __future__ import annotations

import signal

import pytest

from arms_bt import interrupts


@pytest.fixture
def fresh(monkeypatch):
    monkeypatch.setattr(interrupts, "_state", interrupts._State())
    return interrupts._state


def test_a_first_signal_raises_interrupted_with_its_number(fresh):
    with pytest.raises(interrupts.Interrupted) as caught:
        interrupts._handler(signal.SIGTERM, None)
    assert caught.value.signum == signal.SIGTERM and interrupts.exit_status(caught.value) == 143
    assert isinstance(caught.value, KeyboardInterrupt)
    interrupts._handler(signal.SIGINT, None)  # a second one is the watcher thread's: no second raise


def test_a_signal_in_a_deferred_section_is_raised_when_it_ends(fresh):
    done = []
    with pytest.raises(interrupts.Interrupted), interrupts.deferred():
        interrupts._handler(signal.SIGINT, None)
        done.append("the section ran to its end")
    assert done and interrupts.received() == signal.SIGINT


def test_after_finish_signals_are_ignored(fresh):
    interrupts.finish()
    interrupts._handler(signal.SIGINT, None)
    assert interrupts.received() is None


def test_a_plain_keyboard_interrupt_counts_as_sigint(fresh):
    assert interrupts.exit_status(KeyboardInterrupt()) == 130
    assert interrupts.signal_name(15) == "SIGTERM"

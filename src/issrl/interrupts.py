"""Ctrl-C and SIGTERM as a request to stop at the next safe point, not an exception mid-trial.

A trial interrupted half-way leaves the learner in a state no checkpoint may hold (its values
updated for part of a trial), so a run stops between trials: `deferred_interrupts()` records
SIGINT and SIGTERM instead of raising, the experiment loop asks `requested()` after each trial,
saves a checkpoint and raises `Interrupted`, and the command line turns that into one line and
exit status 130. A second Ctrl-C while one is pending stops at once (KeyboardInterrupt), for a
loop that never reaches a safe point.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from types import FrameType

__all__ = ["Interrupted", "deferred_interrupts", "requested"]

_pending: list[int] = []


class Interrupted(Exception):
    """A run stopped on request after `trials` trials; its checkpoint holds them."""

    def __init__(self, run_dir: Path, trials: int, signal_number: int) -> None:
        super().__init__(f"{run_dir} stopped after trial {trials} ({signal.Signals(signal_number).name}); checkpoint saved")
        self.run_dir = run_dir
        self.trials = trials
        self.signal_number = signal_number


def _record(signal_number: int, frame: FrameType | None) -> None:
    if _pending and signal_number == signal.SIGINT:
        raise KeyboardInterrupt
    _pending.append(signal_number)


@contextmanager
def deferred_interrupts() -> Iterator[None]:
    """Within the block, SIGINT and SIGTERM are recorded for `requested()` (main thread only;
    elsewhere, where handlers cannot be installed, signals act as usual)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {number: signal.signal(number, _record) for number in (signal.SIGINT, signal.SIGTERM)}
    _pending.clear()
    try:
        yield
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)
        _pending.clear()


def requested() -> int | None:
    """The signal that asked the run to stop (None: none did)."""
    return _pending[0] if _pending else None

"""Ctrl-C and SIGTERM as a request to stop at the next safe point, not an exception mid-trial.

A trial interrupted half-way leaves the learner in a state no checkpoint may hold (its values
updated for part of a trial), so a run stops between trials: `deferred_interrupts()` records
SIGINT and SIGTERM instead of raising, the experiment loop asks `requested()` after each trial,
saves a checkpoint and raises `Interrupted`, and the command line turns that into one line and
exit status 130. A second Ctrl-C while one is pending stops at once (KeyboardInterrupt), for a
loop that never reaches a safe point. `on_request` lets a loop that waits on others (`issrl
compare` waiting for its worker processes) pass the request on the moment it comes.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from types import FrameType

__all__ = ["ComparisonInterrupted", "Interrupted", "deferred_interrupts", "on_request", "requested"]

_pending: list[int] = []
_listeners: list[Callable[[int], None]] = []
_active = [False]


class Interrupted(Exception):
    """A run stopped on request after `trials` trials; its checkpoint holds them."""

    def __init__(self, run_dir: Path, trials: int, signal_number: int) -> None:
        super().__init__(f"{run_dir} stopped after trial {trials} ({signal.Signals(signal_number).name}); checkpoint saved")
        self.run_dir = run_dir
        self.trials = trials
        self.signal_number = signal_number


class ComparisonInterrupted(Exception):
    """A comparison (`issrl.experiments.compare`) stopped on request after `finished` of its
    `jobs` seeds; `held` says where each running seed stopped and whether a checkpoint holds it."""

    def __init__(self, out_dir: Path, finished: int, jobs: int, held: list[str], signal_number: int | None) -> None:
        name = signal.Signals(signal_number).name if signal_number is not None else "a worker was signalled"
        stops = f"; stopped: {', '.join(held)}" if held else ""
        super().__init__(f"{finished} of {jobs} seeds finished in {out_dir} ({name}){stops}")
        self.out_dir, self.finished, self.jobs, self.held = out_dir, finished, jobs, held


def _record(signal_number: int, frame: FrameType | None) -> None:
    if _pending and signal_number == signal.SIGINT:
        raise KeyboardInterrupt
    _pending.append(signal_number)
    for listener in tuple(_listeners):
        listener(signal_number)


@contextmanager
def deferred_interrupts() -> Iterator[None]:
    """Within the block, SIGINT and SIGTERM are recorded for `requested()` (main thread only;
    elsewhere, where handlers cannot be installed, signals act as usual). A block within another
    shares the outer one's handlers and record."""
    if threading.current_thread() is not threading.main_thread() or _active[0]:
        yield
        return
    previous = {number: signal.signal(number, _record) for number in (signal.SIGINT, signal.SIGTERM)}
    _pending.clear()
    _active[0] = True
    try:
        yield
    finally:
        _active[0] = False
        for number, handler in previous.items():
            signal.signal(number, handler)
        _pending.clear()


@contextmanager
def on_request(listener: Callable[[int], None]) -> Iterator[None]:
    """Within the block, `listener(signal_number)` is called as a stop is requested (from the
    signal handler, so it must be quick), or at once if one already was."""
    _listeners.append(listener)
    try:
        if _pending:
            listener(_pending[0])
        yield
    finally:
        _listeners.remove(listener)


def requested() -> int | None:
    """The signal that asked the run to stop (None: none did)."""
    return _pending[0] if _pending else None

"""Waiting for an event in a test, never for a fixed time: the suite passes on a loaded machine."""

from __future__ import annotations

import time
from collections.abc import Callable

TIMEOUT_S = 600.0
"""How long an event may take on a machine busy with other work before the test fails."""


def wait_for(event: Callable[[], bool], what: str, timeout_s: float = TIMEOUT_S) -> None:
    """Return once `event()` holds (polled every 50 ms); an AssertionError naming `what` after `timeout_s`."""
    deadline = time.monotonic() + timeout_s
    while not event():
        if time.monotonic() > deadline:
            raise AssertionError(f"waited {timeout_s:.0f} s for {what}")
        time.sleep(0.05)

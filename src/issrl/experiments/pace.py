"""How long the rest of a run will take, from the pace of its trials so far (the progress bars).

A run's trials are not paced alike: they get shorter as the learner starts to score (a goal ends a
trial early) and a learner's cost per step changes as it learns. The pace is an exponentially
weighted mean of the trials' durations whose span grows with the trials seen (a fifth of them, at
least 5), so it follows the recent trials but steadies as the run goes on; `benchmarks/time_left.py`
replays finished runs to measure its error against the mean pace of every trial so far
(docs/experiments.md, "Runs on disk"). An estimate, then, not a promise.
"""

from __future__ import annotations

__all__ = ["MIN_TRIALS", "Pace"]

MIN_TRIALS = 5
"""Trials before an estimate is given."""


class Pace:
    """The recent seconds per trial of one run, updated trial by trial."""

    def __init__(self) -> None:
        self.trials = 0
        self.seconds_per_trial = 0.0

    def update(self, seconds: float) -> None:
        """One more trial took `seconds`."""
        self.trials += 1
        if self.trials == 1:
            self.seconds_per_trial = seconds
            return
        weight = 2.0 / (1.0 + max(MIN_TRIALS, self.trials // 5))
        self.seconds_per_trial += weight * (seconds - self.seconds_per_trial)

    def time_left(self, trials_left: int) -> float | None:
        """Seconds the remaining trials will take at this pace (None before `MIN_TRIALS` trials)."""
        if self.trials < MIN_TRIALS:
            return None
        return self.seconds_per_trial * trials_left

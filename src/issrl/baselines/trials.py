"""What every baseline shares with the paper's learner: trials, their seeds and their log.

A baseline is trained like `issrl.agent.ISSAgent`: `train(env, trials)` runs that many trials
(episodes), each reset with `issrl.seeding.trial_seed(seed, trial)`, and returns a
`issrl.agent.TrainingLog` with one row a trial. A trial succeeds by the learner's own rule,
`issrl.agent.is_success`. Actions are chosen epsilon-greedily with ties broken at random.
"""

from __future__ import annotations

import time
from abc import ABC, abstractmethod
from collections.abc import Callable
from typing import Any, NamedTuple

import gymnasium as gym
import numpy as np

from issrl.agent import TrainingLog
from issrl.seeding import trial_seed

__all__ = ["TrialLearner", "TrialOutcome", "epsilon_greedy", "greedy"]


class TrialOutcome(NamedTuple):
    """How one trial ended."""

    success: bool
    steps: int
    env_return: float


def greedy(values: np.ndarray, rng: np.random.Generator) -> int:
    """The index of the largest value, ties broken at random."""
    return int(rng.choice(np.flatnonzero(values == values.max())))


def epsilon_greedy(values: np.ndarray, epsilon: float, rng: np.random.Generator) -> int:
    """A uniformly random index with probability epsilon, else `greedy`."""
    if rng.random() < epsilon:
        return int(rng.integers(len(values)))
    return greedy(values, rng)


class TrialLearner(ABC):
    """A learner trained trial by trial with seeded resets, logging as `ISSAgent.train` does.

    Subclasses implement `_run_trial` (one learning episode from a reset with the given seed)
    and `size` (the states or parameters that describe what was learned).
    """

    seed: int
    trials_done_: int

    size_unit: str = "states"
    """What `size` counts: "states" (a table) or "parameters" (a function approximator)."""

    @property
    @abstractmethod
    def size(self) -> int:
        """States (tabular learners) or learned parameters (function approximators)."""

    @abstractmethod
    def _run_trial(self, env: gym.Env, reset_seed: int) -> TrialOutcome:
        """One learning trial from `env.reset(seed=reset_seed)`."""

    def train(
        self, env: gym.Env, trials: int, callback: Callable[[int, dict[str, Any]], Any] | None = None
    ) -> TrainingLog:
        """Learn for `trials` trials, continuing where a previous call stopped.

        Args:
            env: the task.
            trials: number of trials to run.
            callback: called after each trial as callback(trial, row); False stops early.
        """
        if not isinstance(trials, int) or isinstance(trials, bool) or trials < 0:
            raise ValueError(f"trials={trials!r} must be a non-negative integer")
        log = TrainingLog()
        for _ in range(trials):
            started = time.perf_counter()
            trial = self.trials_done_
            outcome = self._run_trial(env, trial_seed(self.seed, trial))
            self.trials_done_ += 1
            row = {
                "trial": trial,
                "success": outcome.success,
                "steps": outcome.steps,
                "env_return": outcome.env_return,
                "n_states": self.size,
                "n_data": 0,
                "wall_time_s": time.perf_counter() - started,
            }
            log.append(row)
            if callback is not None and callback(trial, row) is False:
                break
        return log

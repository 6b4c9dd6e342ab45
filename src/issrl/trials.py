"""The trial protocol every agent trains through: trials, their seeds, reset options and log.

An agent is trained trial by trial (`train(env, trials)`): trial k is reset with
`issrl.seeding.trial_seed(seed, k)`, so every agent meets the same starts on the same seed and a
resumed run replays exactly; `reset_options(k)` may give each trial reset options of its own
(a start preset, Fig. 6's ball change); the log has one row a trial; a callback
after each trial may stop training. A trial reaches the goal by `is_success`.

This module sits below the learner and the baselines alike, so neither depends on the other.
"""

from __future__ import annotations

import math
import time
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any, NamedTuple

import gymnasium as gym
import numpy as np

from issrl.seeding import trial_seed

__all__ = [
    "SUCCESS_RULES", "Budget", "Callback", "ResetOptions", "TrainingLog", "TrialLearner", "TrialOutcome", "budget",
    "check_success_rule", "check_trials", "describe_success_rule", "epsilon_greedy", "greedy", "is_success", "return_rule",
]

SUCCESS_RULES = ("positive_reward", "terminated", "return>=X")
"""What counts as a successful trial: a report of the task's, apart from any learner's objective."""

_RETURN_RULE = "return>="

Callback = Callable[[int, dict[str, Any]], Any]
"""Called after each trial as callback(trial, row); a return value of False stops training."""

ResetOptions = Callable[[int], dict[str, Any] | None]
"""The reset options of trial k (e.g. {"start": "easy"} or {"ball_radius": 0.16}), or None."""


def is_success(terminated: bool, truncated: bool, reward: float, episode_return: float, success_when: str) -> bool:
    """Whether a step made its trial a success, by the task's rule:

    - "terminated": a terminal state, not a time limit (MountainCar, Acrobot: the goal ends them);
    - "positive_reward": a terminating step that paid > 0 (the soccer task's goal, not its ball
      out of play);
    - "return>=X": a trial that ended either way with a return of at least X (a task whose
      termination is not a goal: the registry's reward threshold, CartPole-v1's 475).

    >>> is_success(False, True, 1.0, 480.0, "return>=475"), is_success(False, True, 1.0, 480.0, "terminated")
    (True, False)
    >>> is_success(False, False, 1.0, 480.0, "return>=475")  # the trial goes on
    False
    """
    if success_when.startswith(_RETURN_RULE):
        return (terminated or truncated) and episode_return >= float(success_when[len(_RETURN_RULE):])
    return terminated and (success_when == "terminated" or reward > 0.0)


def check_success_rule(success_when: Any) -> str:
    """`success_when` if it is one of `SUCCESS_RULES` (X a finite number), else a ValueError naming it."""
    if isinstance(success_when, str) and success_when.startswith(_RETURN_RULE):
        try:
            if math.isfinite(float(success_when[len(_RETURN_RULE):])):
                return success_when
        except ValueError:
            pass
    elif success_when in SUCCESS_RULES[:2]:
        return str(success_when)
    raise ValueError(f"success_when={success_when!r} is not one of {list(SUCCESS_RULES)} (X a finite number)")


def describe_success_rule(success_when: str) -> str:
    """A rule of success in words, for tables and logs.

    >>> describe_success_rule("return>=475")
    'a return of at least 475, however the trial ended'
    """
    if success_when.startswith(_RETURN_RULE):
        return f"a return of at least {success_when[len(_RETURN_RULE):]}, however the trial ended"
    if success_when == "terminated":
        return "a termination (a terminal state, not the time limit)"
    return "a termination that paid a positive reward (a goal)"


def return_rule(threshold: float) -> str:
    """The rule "return>=X" for a threshold X (a registry entry's `reward_threshold`).

    >>> return_rule(475.0), return_rule(-110)
    ('return>=475', 'return>=-110')
    """
    return check_success_rule(f"{_RETURN_RULE}{float(threshold):g}")


def greedy(values: np.ndarray, rng: np.random.Generator) -> int:
    """The index of the largest value, ties broken at random (no draw when there is no tie)."""
    return int(rng.choice(np.flatnonzero(values == values.max())))


def epsilon_greedy(values: np.ndarray, epsilon: float, rng: np.random.Generator) -> int:
    """A uniformly random index with probability epsilon, else `greedy`."""
    if rng.random() < epsilon:
        return int(rng.integers(len(values)))
    return greedy(values, rng)


class TrialOutcome(NamedTuple):
    """How one trial ended."""

    success: bool
    steps: int
    env_return: float


@dataclass
class TrainingLog:
    """One row per trial: what `train` returns."""

    trial: list[int] = field(default_factory=list)
    success: list[bool] = field(default_factory=list)
    steps: list[int] = field(default_factory=list)
    env_return: list[float] = field(default_factory=list)
    n_states: list[int] = field(default_factory=list)
    n_data: list[int] = field(default_factory=list)
    wall_time_s: list[float] = field(default_factory=list)

    def __len__(self) -> int:
        return len(self.trial)

    def append(self, row: dict[str, Any]) -> None:
        """Add one trial's row (a value for every column)."""
        for name in self.__dataclass_fields__:
            getattr(self, name).append(row[name])

    def rows(self) -> list[dict[str, Any]]:
        """The log as a list of dicts (one per trial), e.g. for a CSV writer."""
        columns = asdict(self)
        return [{name: columns[name][i] for name in columns} for i in range(len(self))]


def check_trials(trials: Any) -> int:
    """`trials` if it is a non-negative integer, else a ValueError naming it."""
    if not isinstance(trials, int) or isinstance(trials, bool) or trials < 0:
        raise ValueError(f"trials={trials!r} must be a non-negative integer")
    return trials


class Budget(NamedTuple):
    """A `train` call's budget: a number of trials, or of environment steps (the trial that
    reaches them runs to its end); exactly one is given."""

    trials: int | None
    steps: int | None

    def left(self, trials_run: int, steps_run: int) -> bool:
        """Whether another trial runs after `trials_run` trials of `steps_run` steps in all."""
        if self.trials is not None:
            return trials_run < self.trials
        assert self.steps is not None
        return steps_run < self.steps


def budget(trials: int | None, steps: int | None) -> Budget:
    """The budget of `trials` trials or `steps` steps; a ValueError naming what is wrong."""
    if (trials is None) == (steps is None):
        raise ValueError(f"give trials or steps, not both nor neither (trials={trials!r}, steps={steps!r})")
    if steps is not None and (not isinstance(steps, int) or isinstance(steps, bool) or steps < 0):
        raise ValueError(f"steps={steps!r} must be a non-negative integer")
    return Budget(None if trials is None else check_trials(trials), steps)


class TrialLearner(ABC):
    """A learner trained trial by trial with seeded resets.

    Subclasses implement `_run_trial` (one learning trial from a reset with the given seed and
    options), `size` (the states or parameters that describe what was learned) and, if they
    store data, `n_data`.
    """

    seed: int
    trials_done_: int

    size_unit: str = "states"
    """What `size` counts: "states" (a table) or "parameters" (a function approximator)."""

    @property
    @abstractmethod
    def size(self) -> int:
        """States (tabular learners) or learned parameters (function approximators)."""

    @property
    def n_data(self) -> int:
        """Stored data (0 for learners that keep none)."""
        return 0

    @abstractmethod
    def _run_trial(self, env: gym.Env, reset_seed: int, options: dict[str, Any] | None) -> TrialOutcome:
        """One learning trial from `env.reset(seed=reset_seed, options=options)`."""

    resumable: bool = False
    """Whether `learned_state` and `restore_learned_state` make a checkpoint of this learner."""

    def learned_state(self) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """Everything training changed, as plain data (numeric arrays and a JSON document): a
        checkpoint that `restore_learned_state` replays exactly on a learner built afresh with
        the same settings and seed (`issrl compare` resumes an interrupted seed from it)."""
        raise NotImplementedError(f"{type(self).__name__} keeps no checkpoint")

    def restore_learned_state(self, arrays: dict[str, np.ndarray], document: dict[str, Any]) -> None:
        """Take up the state `learned_state` gave (on a learner built with the same settings)."""
        raise NotImplementedError(f"{type(self).__name__} keeps no checkpoint")

    def _before_training(self, env: gym.Env) -> None:
        """Checks and set-up before the first trial of a `train` call (nothing by default)."""

    def train(
        self, env: gym.Env, trials: int | None = None, callback: Callback | None = None,
        reset_options: ResetOptions | None = None, *, steps: int | None = None,
    ) -> TrainingLog:
        """Learn for `trials` trials, or for trials until `steps` environment steps are done (the
        trial that reaches them runs to its end), continuing where a previous call stopped.

        Args:
            env: the task.
            trials: number of trials to run (or give `steps`).
            callback: called after each trial as callback(trial, row); False stops early.
            reset_options: the reset options of each trial by its number (None: none).
            steps: environment steps to run at least (or give `trials`).
        """
        plan = budget(trials, steps)
        self._before_training(env)
        log, steps_run = TrainingLog(), 0
        while plan.left(len(log), steps_run):
            started = time.perf_counter()
            trial = self.trials_done_
            options = reset_options(trial) if reset_options is not None else None
            outcome = self._run_trial(env, trial_seed(self.seed, trial), options)
            self.trials_done_ += 1
            steps_run += outcome.steps
            row = {
                "trial": trial,
                "success": outcome.success,
                "steps": outcome.steps,
                "env_return": outcome.env_return,
                "n_states": self.size,
                "n_data": self.n_data,
                "wall_time_s": time.perf_counter() - started,
            }
            log.append(row)
            if callback is not None and callback(trial, row) is False:
                break
        return log

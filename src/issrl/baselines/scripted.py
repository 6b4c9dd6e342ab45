"""The references of the comparison that learn nothing, run trial by trial like a learner.

- `ScriptedAgent`: `issrl.envs.scripted.ScriptedShooter`, which reads the simulator's true poses
  (what no learner sees): the ceiling of the task ("of scripted" in the tables).
- `ReactiveAgent`: `issrl.envs.reactive.FeatureController`, the hand-written shooter that sees only
  the five features: the reactive ceiling a learner over the paper's states is held against
  ("of reactive" in the tables).

Their success over the same seeded trials is what the learners are measured against.
"""

from __future__ import annotations

from abc import abstractmethod
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

from issrl.envs.reactive import FeatureController
from issrl.envs.scripted import ScriptedShooter
from issrl.trials import TrialLearner, TrialOutcome, is_success

__all__ = ["ReactiveAgent", "ScriptedAgent"]


class _ControllerAgent(TrialLearner):
    """Runs a fixed controller, made afresh for every trial, on seeded trials; `size` is 0."""

    def __init__(self, seed: int = 0) -> None:
        self.seed = seed
        self.trials_done_ = 0

    resumable = True

    @property
    def size(self) -> int:
        return 0

    def learned_state(self) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """Only the trials done: the controller learns nothing and draws nothing at random."""
        return {}, {"trials_done": self.trials_done_}

    def restore_learned_state(self, arrays: dict[str, np.ndarray], document: dict[str, Any]) -> None:
        self.trials_done_ = int(document["trials_done"])

    @abstractmethod
    def _controller(self, env: gym.Env) -> Callable[[np.ndarray], int]:
        """The controller of one trial on `env`."""

    def _run_trial(self, env: gym.Env, reset_seed: int, options: dict[str, Any] | None) -> TrialOutcome:
        controller = self._controller(env)
        observation, _ = env.reset(seed=reset_seed, options=options)
        steps, env_return = 0, 0.0
        while True:
            observation, reward, terminated, truncated, _ = env.step(controller(observation))
            steps += 1
            env_return += float(reward)
            if terminated or truncated:
                return TrialOutcome(is_success(terminated, truncated, float(reward), env_return, "positive_reward"), steps, env_return)


class ScriptedAgent(_ControllerAgent):
    """Runs `ScriptedShooter` (ground truth) on seeded trials."""

    def _controller(self, env: gym.Env) -> Callable[[np.ndarray], int]:
        return ScriptedShooter(env)


class ReactiveAgent(_ControllerAgent):
    """Runs `FeatureController` (the five features alone) on seeded trials."""

    def _controller(self, env: gym.Env) -> Callable[[np.ndarray], int]:
        return FeatureController()

"""Recording a run's control steps for the swap experiments' cut support (docs/research-log.md, "Cuts
that a run's returns support").

`StepRecorder` wraps an environment and keeps every step taken through it; `StepRecorder.steps`
turns them into the `issrl.segmentation.cut_support.RecordedSteps` that `supported_cuts` rates.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from issrl.segmentation.cut_support import RecordedSteps, step_returns

__all__ = ["StepRecorder"]


class StepRecorder(gym.Wrapper):
    """Keeps every control step taken through it: the observation it started from, the action,
    the reward and how it ended (`steps` turns them into `RecordedSteps`)."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self._rows: list[tuple[np.ndarray, int, float, bool, bool]] = []
        self._last: np.ndarray | None = None

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self._last = np.array(obs, dtype=np.float64)
        return obs, info

    def step(self, action: Any) -> tuple[Any, Any, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        if self._last is None:
            raise RuntimeError("step() before reset()")
        self._rows.append((self._last, int(action), float(reward), bool(terminated), bool(truncated)))
        self._last = np.array(obs, dtype=np.float64)
        return obs, reward, terminated, truncated, info

    def steps(self, gamma: float, step_cost: float, goal_reward: float, failure_reward: float) -> RecordedSteps:
        """The recorded whole trials (an unfinished last one is left out) with their returns to go
        under rewards per control step (`step_returns`; a goal is a termination with a positive
        reward)."""
        rows = self._rows
        ends = np.array([terminated or truncated for *_, terminated, truncated in rows], dtype=bool)
        whole = int(np.flatnonzero(ends)[-1]) + 1 if ends.any() else 0
        rows, ends = rows[:whole], ends[:whole]
        dim = self.observation_space.shape[0]
        points = np.array([row[0] for row in rows], dtype=np.float64).reshape(whole, dim)
        reward = np.array([row[2] for row in rows], dtype=np.float64)
        terminated = np.array([row[3] for row in rows], dtype=bool)
        trials = np.concatenate([[0], np.cumsum(ends[:-1])]).astype(np.int64) if whole else np.zeros(0, np.int64)
        returns = step_returns(terminated, terminated & (reward > 0), ends, gamma, step_cost, goal_reward, failure_reward)
        return RecordedSteps(points, np.array([row[1] for row in rows], dtype=np.int64), trials, returns)

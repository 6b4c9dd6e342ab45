"""The step recorder of the swap experiments' cut support: whole trials, their returns to go."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

from research.step_recorder import StepRecorder


class _Scripted(gym.Env):
    """Observation = the step's index in the trial; each trial's (reward, terminated, truncated) are scripted."""

    observation_space = spaces.Box(0.0, 10.0, shape=(1,), dtype=np.float64)
    action_space = spaces.Discrete(2)

    def __init__(self, trials):
        self.trials, self.trial, self.t = trials, -1, 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.trial, self.t = self.trial + 1, 0
        return np.array([0.0]), {}

    def step(self, action):
        reward, terminated, truncated = self.trials[self.trial][self.t]
        self.t += 1
        return np.array([float(self.t)]), reward, terminated, truncated, {}


def test_the_recorder_values_goals_failures_and_time_limits_and_drops_an_unfinished_trial():
    goal = [(0.0, False, False), (1.0, True, False)]
    failure = [(0.0, True, False)]
    cut = [(0.0, False, True)]
    unfinished = [(0.0, False, False), (0.0, False, False)]
    env = StepRecorder(_Scripted([goal, failure, cut, unfinished]))
    for trial in range(4):
        env.reset()
        for _ in range(2 if trial in (0, 3) else 1):
            env.step(trial % 2)
    steps = env.steps(gamma=0.5, step_cost=0.1, goal_reward=1.0, failure_reward=-1.0)
    assert steps.points[:, 0].tolist() == [0.0, 1.0, 0.0, 0.0]  # the output each step started from
    assert steps.primitives.tolist() == [0, 0, 1, 0] and steps.trials.tolist() == [0, 0, 1, 2]
    endless = -0.1 / (1 - 0.5)
    assert steps.returns == pytest.approx([-0.1 + 0.5 * 0.9, 0.9, -1.1, -0.1 + 0.5 * endless])



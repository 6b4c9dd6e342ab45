"""Small deterministic tasks written for the learner's tests."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces


class PointRobot2D(gym.Env):
    """A point in the unit square moved by five primitives (+x, -x, +y, -y, stay) of 0.05.

    The goal is the corner square x > 0.8 and y > 0.8 (reward 1, terminated). Walls clip the
    position, so a primitive's gradient drops to zero at a wall: the local models change there.
    Trials start in the lower-left quarter and are truncated after 80 steps.
    """

    metadata = {"render_modes": []}
    step_size = 0.05
    moves = np.array([[1, 0], [-1, 0], [0, 1], [0, -1], [0, 0]], dtype=np.float64)

    def __init__(self) -> None:
        self.observation_space = spaces.Box(0.0, 1.0, shape=(2,), dtype=np.float32)
        self.action_space = spaces.Discrete(5)
        self._position = np.zeros(2)
        self._steps = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._position = self.np_random.uniform(0.0, 0.5, size=2)
        self._steps = 0
        return self._position.astype(np.float32), {}

    def step(self, action):
        self._position = np.clip(self._position + self.step_size * self.moves[int(action)], 0.0, 1.0)
        self._steps += 1
        goal = bool(np.all(self._position > 0.8))
        return self._position.astype(np.float32), float(goal), goal, self._steps >= 80 and not goal, {}


class UnboundedPoint(PointRobot2D):
    """`PointRobot2D` seen in other units: each observation is the position times `scale` (one
    factor per feature), in a `Box` with no bounds."""

    def __init__(self, scale: tuple[float, float] = (1.0, 1.0)) -> None:
        super().__init__()
        self.scale = np.asarray(scale, dtype=np.float64)
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(2,), dtype=np.float64)

    def reset(self, *, seed=None, options=None):
        obs, info = super().reset(seed=seed, options=options)
        return self._position * self.scale, info

    def step(self, action):
        _, reward, terminated, truncated, info = super().step(action)
        return self._position * self.scale, reward, terminated, truncated, info


class Flicker(gym.Env):
    """A 1-D sensor that alternates between two readings for 20 steps, whatever the action.

    With `lost=True` the second reading is +2, the lost-object constant of a feature declared
    in `lost_position_features`: every step then crosses a visibility change.
    """

    metadata = {"render_modes": []}

    def __init__(self, lost: bool) -> None:
        self.observation_space = spaces.Box(-2.0, 2.0, shape=(1,), dtype=np.float32)
        self.action_space = spaces.Discrete(2)
        self.readings = (0.5, 2.0 if lost else 0.6)
        self._steps = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._steps = 0
        return np.array([self.readings[0]], dtype=np.float32), {}

    def step(self, action):
        self._steps += 1
        reading = self.readings[self._steps % 2]
        return np.array([reading], dtype=np.float32), 0.0, False, self._steps >= 20, {}


class Corridor(gym.Env):
    """A position on [0, length] moved by +step (action 0) or -step (action 1, with two actions).

    The goal is x >= length - 1 (reward 1, terminated); trials start at `start` and are truncated
    after `max_steps` steps. Deterministic: hand-computable updates.
    """

    metadata = {"render_modes": []}

    def __init__(self, length: float = 4.0, step: float = 0.5, start: float = 0.25, n_actions: int = 1,
                 max_steps: int = 100) -> None:
        self.observation_space = spaces.Box(0.0, length, shape=(1,), dtype=np.float32)
        self.action_space = spaces.Discrete(n_actions)
        self.length, self.step_size, self.start, self.max_steps = length, step, start, max_steps
        self._x, self._steps = start, 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._x, self._steps = self.start, 0
        return np.array([self._x], dtype=np.float32), {}

    def step(self, action):
        move = self.step_size if int(action) == 0 else -self.step_size
        self._x = float(np.clip(self._x + move, 0.0, self.length))
        self._steps += 1
        goal = self._x >= self.length - 1.0
        return np.array([self._x], dtype=np.float32), float(goal), goal, self._steps >= self.max_steps and not goal, {}


class TwoExits(gym.Env):
    """A position on [0, 1] moved by +0.05 (action 0) or -0.05 (action 1); both ends are goals
    (reward 1, terminated). Trials start uniformly in [0.05, 0.95] and are truncated after 12
    steps, so one action everywhere scores only from the starts within 0.6 of its end, and both
    ends are reached from every start only by an action that depends on the side."""

    metadata = {"render_modes": []}

    def __init__(self) -> None:
        self.observation_space = spaces.Box(0.0, 1.0, shape=(1,), dtype=np.float32)
        self.action_space = spaces.Discrete(2)
        self._x = 0.0
        self._steps = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._x = float(self.np_random.uniform(0.05, 0.95))
        self._steps = 0
        return np.array([self._x], dtype=np.float32), {}

    def step(self, action):
        self._x = float(np.clip(self._x + (0.05 if int(action) == 0 else -0.05), 0.0, 1.0))
        self._steps += 1
        goal = self._x >= 1.0 or self._x <= 0.0
        return np.array([self._x], dtype=np.float32), float(goal), goal, self._steps >= 12 and not goal, {}


class Pit(gym.Env):
    """A position on [0, 4] moved by +0.5 (action 0) or -0.5 (action 1), paid +1 for every step it
    stays out of the pit at x <= 0, where the trial terminates (paid 0). Trials start at x = 1 and
    are truncated after 30 steps: termination is failure, the best return is 30 (keep away)."""

    metadata = {"render_modes": []}

    def __init__(self) -> None:
        self.observation_space = spaces.Box(0.0, 4.0, shape=(1,), dtype=np.float32)
        self.action_space = spaces.Discrete(2)
        self._x, self._steps = 1.0, 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._x, self._steps = 1.0, 0
        return np.array([self._x], dtype=np.float32), {}

    def step(self, action):
        self._x = float(np.clip(self._x + (0.5 if int(action) == 0 else -0.5), 0.0, 4.0))
        self._steps += 1
        fell = self._x <= 0.0
        return np.array([self._x], dtype=np.float32), 0.0 if fell else 1.0, fell, self._steps >= 30 and not fell, {}

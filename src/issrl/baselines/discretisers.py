"""Fixed state spaces for the tabular baselines: the predecessor's 319 states and a uniform grid.

- `Grid319`: the hand-designed state space of Asada et al. (1995), the paper's predecessor and its
  ref. [1]: the ball is left / centre / right x small / medium / large, or lost to the left or the
  right (11 states); the goal is left / centre / right x small / medium / large x oriented left /
  frontal / right, or lost to the left or right (29 states); 11 x 29 = 319 states.
- `UniformGrid`: the same number of equal bins along every feature between given bounds, the
  "fine segmentation" the paper's introduction argues against (5 bins on 5 features: 3,125 states).

Each maps a feature vector to a state index in `range(n_states)`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from issrl.envs.soccer import LOST_POSITION

__all__ = ["Grid319", "SOCCER_UNIFORM_BOUNDS", "UniformGrid", "check_observation"]


def check_observation(observation: np.ndarray, dim: int) -> np.ndarray:
    """A feature vector of `dim` finite values as floats; anything else raises naming it."""
    s = np.asarray(observation, dtype=np.float64)
    if s.shape != (dim,):
        raise ValueError(f"observation has shape {s.shape}, expected ({dim},)")
    if not np.all(np.isfinite(s)):
        raise ValueError(f"observation {s.tolist()} holds a non-finite value")
    return s


def _three_way(value: float, low: float, high: float) -> int:
    """0 below `low`, 2 at or above `high`, 1 between."""
    return 0 if value < low else (2 if value >= high else 1)


@dataclass(frozen=True)
class Grid319:
    """Asada et al. (1995)'s 319 hand-designed states over the soccer task's five features.

    The thresholds are this task's, chosen so that each class holds roughly a third of the views
    seen while the scripted shooter (a random primitive three steps in ten) plays easy and paper starts
    (33,374 steps; 33rd / 67th percentiles measured: visible ball size 0.170 / 0.304, goal size
    0.276 / 0.425, goal orientation -0.0087 / 0.0109 rad), rounded:

    - position (ball and goal): left below -`centre_half_width`, right at or above it; lost when
      |x| >= `lost_threshold` (the features read +-L = +-2 then), on the side of its sign;
    - ball size: small below 0.17, large at or above 0.30;
    - goal size: small below 0.28, large at or above 0.42;
    - goal orientation: frontal within +-0.01 rad, "seen from the left" above (positive), "from
      the right" below.

    State index: ball_state * 29 + goal_state, where ball_state = 3 * position + size for a visible
    ball (0..8), 9 lost-left, 10 lost-right; goal_state = 9 * position + 3 * size + orientation
    (0..26), 27 lost-left, 28 lost-right.
    """

    centre_half_width: float = 1.0 / 3.0
    ball_size_thresholds: tuple[float, float] = (0.17, 0.30)
    goal_size_thresholds: tuple[float, float] = (0.28, 0.42)
    frontal_orientation_rad: float = 0.01
    lost_threshold: float = 1.5

    n_states: int = 319
    ball_states: int = 11
    goal_states: int = 29

    def ball_state(self, x: float, size: float) -> int:
        """0..8 for a visible ball (3 x position + size), 9 lost on the left, 10 on the right."""
        if abs(x) >= self.lost_threshold:
            return 9 if x < 0 else 10
        position = _three_way(x, -self.centre_half_width, self.centre_half_width)
        return 3 * position + _three_way(size, *self.ball_size_thresholds)

    def goal_state(self, x: float, size: float, orientation: float) -> int:
        """0..26 for a visible goal (9 x position + 3 x size + orientation), 27 lost left, 28 right."""
        if abs(x) >= self.lost_threshold:
            return 27 if x < 0 else 28
        position = _three_way(x, -self.centre_half_width, self.centre_half_width)
        size_class = _three_way(size, *self.goal_size_thresholds)
        facing = _three_way(orientation, -self.frontal_orientation_rad, self.frontal_orientation_rad)
        return 9 * position + 3 * size_class + facing

    def state(self, observation: np.ndarray) -> int:
        """The state of a feature vector (ball x, ball size, goal x, goal size, goal orientation)."""
        s = check_observation(observation, 5)
        return self.ball_state(s[0], s[1]) * self.goal_states + self.goal_state(s[2], s[3], s[4])


SOCCER_UNIFORM_BOUNDS = ((-LOST_POSITION, 0.0, -LOST_POSITION, 0.0, -0.1), (LOST_POSITION, 0.5, LOST_POSITION, 1.0, 0.1))
"""Bounds of the soccer features for a uniform grid: with 5 bins the position bins are lost-left,
left, centre, right, lost-right (edges at +-0.4 and +-1.2); sizes and orientation span what is seen
(values beyond a bound fall into the end bin)."""


@dataclass(frozen=True)
class UniformGrid:
    """`bins` equal bins per feature between `low` and `high`; values outside go to the end bins.

    State index: the bins' indices read as the digits of a number in base `bins`, feature 0 the
    most significant.
    """

    low: tuple[float, ...]
    high: tuple[float, ...]
    bins: int = 5

    def __post_init__(self) -> None:
        if not isinstance(self.bins, int) or isinstance(self.bins, bool) or self.bins < 1:
            raise ValueError(f"bins={self.bins!r} must be a positive integer")
        low, high = np.asarray(self.low, dtype=np.float64), np.asarray(self.high, dtype=np.float64)
        if low.shape != high.shape or low.ndim != 1 or not np.all(np.isfinite(low)) or not np.all(np.isfinite(high)):
            raise ValueError(f"low={self.low!r} and high={self.high!r} must be finite vectors of one length")
        if not np.all(high > low):
            raise ValueError(f"every high must exceed its low: low={self.low!r}, high={self.high!r}")
        object.__setattr__(self, "low", tuple(low.tolist()))
        object.__setattr__(self, "high", tuple(high.tolist()))

    @property
    def n_states(self) -> int:
        return self.bins ** len(self.low)

    def state(self, observation: np.ndarray) -> int:
        """The grid cell of a feature vector."""
        s = check_observation(observation, len(self.low))
        low, high = np.asarray(self.low), np.asarray(self.high)
        cells = np.clip(np.floor((s - low) / (high - low) * self.bins), 0, self.bins - 1).astype(np.int64)
        index = 0
        for cell in cells:
            index = index * self.bins + int(cell)
        return index

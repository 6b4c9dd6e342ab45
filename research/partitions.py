"""Partitions for the swap experiments (`research.diagnosis`): instruments, not baselines.

- `PositionGrid`: 20 states over three of the five features, the ball's and the goal's image
  positions in three bins each and the ball near or far, with the ball lost to either side: a
  coarse grid of the features the reactive shooter's choices turn on, without its oblique rule.
- `ControllerPartition`: an observation's state is the action a controller would take there
  (with the reactive shooter, `issrl.envs.reactive.FeatureController`: seven states, one per
  primitive). Q-learning over it learns only which action each state names, so it measures what
  the learner's values and exploration can do given states that cut where the action changes
  (docs/research-log.md, "Diagnosis").
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from issrl.baselines.discretisers import check_observation

__all__ = ["ControllerPartition", "PositionGrid"]


class PositionGrid:
    """The ball's image x in three bins (edges -1/3 and 1/3, thirds of the visible range), the
    goal's image x in three (edges -0.4 and 0.4, thirds of [-1.2, 1.2]; a lost goal, at +-2, falls
    in the end bin of its side), and the ball near (size above 0.3, `FeatureController.near_size`)
    or far: 18 states, and 2 more for the ball lost to the left or the right (size 0). A value on
    an edge falls in the lower bin. The goal's size and orientation are not read.

    State index: 0 / 1 for the ball lost left / right; else 2 + 2 (3 i + j) + k for ball bin i,
    goal bin j and k = 1 when near.
    """

    BALL_EDGES: ClassVar[tuple[float, float]] = (-1.0 / 3.0, 1.0 / 3.0)
    GOAL_EDGES: ClassVar[tuple[float, float]] = (-0.4, 0.4)
    NEAR_SIZE: ClassVar[float] = 0.3

    @property
    def n_states(self) -> int:
        return 20

    def state(self, observation: np.ndarray) -> int:
        ball_x, ball_size, goal_x, _, _ = check_observation(observation, 5)
        if ball_size == 0.0:
            return 0 if ball_x < 0.0 else 1
        i = int(np.searchsorted(self.BALL_EDGES, ball_x))
        j = int(np.searchsorted(self.GOAL_EDGES, goal_x))
        return 2 + 2 * (3 * i + j) + int(ball_size > self.NEAR_SIZE)


@dataclass(frozen=True)
class ControllerPartition:
    """The states a controller's choices make: an observation's state is the action it would take.

    Args:
        controller: `controller(observation) -> action`, a reactive policy (no memory).
        n_states: how many actions it chooses among; a choice outside `range(n_states)` is an error.
    """

    controller: Callable[[np.ndarray], int]
    n_states: int

    def __post_init__(self) -> None:
        if self.n_states < 1:
            raise ValueError(f"n_states={self.n_states} must be at least 1")

    def state(self, observation: np.ndarray) -> int:
        choice = int(self.controller(np.asarray(observation, dtype=np.float64)))
        if not 0 <= choice < self.n_states:
            raise ValueError(f"the controller chose {choice}, outside the partition's {self.n_states} states")
        return choice


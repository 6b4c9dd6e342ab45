"""Policy B's halves by a threshold cut that best separates goal outcomes (beyond the paper, 4.2).

Policy B divides a state in two where one primitive led both to the goal and elsewhere. Our reading
of the paper divides it by 2-means seeded at the centroids of the goal-leading and of the other
data; on the soccer task's `paper` starts that drifts toward the direction of most spread and
never cuts along what decides a shot, the ball's image position against the goal's (docs/research-log.md, "On
`paper` starts"). The oblique cut instead searches the thresholds along each scaled feature and
along the difference of every two of them, and keeps the one whose sides' goal shares differ most
by a two-proportion z:

    z = |p_1 - p_2| / sqrt(p (1 - p) (1 / n_1 + 1 / n_2))

where n_i counts the outcomes on side i (a datum carries as many as the actions that passed it),
p_i their goal share and p the pooled share. Whether the split is then kept is policy B's own test
(`issrl.segmentation.halves`), on the halves this cut makes.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

__all__ = ["GoalCut", "best_goal_cut", "cut_directions"]


@dataclass(frozen=True)
class GoalCut:
    """A threshold cut of the scaled sensor space: the side of x is `x @ direction > threshold`."""

    direction: np.ndarray
    threshold: float
    z: float

    def beyond(self, points: np.ndarray) -> np.ndarray:
        """Whether each row of `points` (scaled) lies beyond the threshold."""
        return np.asarray(points) @ self.direction > self.threshold


def cut_directions(dim: int) -> np.ndarray:
    """The candidate directions: each unit axis, then e_i - e_j for every i < j.

    >>> cut_directions(3).tolist()
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, -1.0, 0.0], [1.0, 0.0, -1.0], [0.0, 1.0, -1.0]]
    """
    eye = np.eye(dim)
    return np.array([*eye, *(eye[i] - eye[j] for i, j in itertools.combinations(range(dim), 2))])


def best_goal_cut(points: np.ndarray, goals: np.ndarray, others: np.ndarray, min_outcomes: int) -> GoalCut | None:
    """The threshold along a candidate direction whose sides' goal shares differ most (largest z).

    Args:
        points: (n, d) scaled sensor outputs of the data.
        goals, others: (n,) goal and other outcomes each datum saw.
        min_outcomes: each side needs at least this many outcomes.

    Returns:
        The cut (its threshold midway between the two projections it falls between), or None when
        no threshold leaves `min_outcomes` on both sides, or the data saw no goal or no other.

    >>> x = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]])
    >>> cut = best_goal_cut(x, goals=np.array([0, 0, 4, 4]), others=np.array([4, 4, 0, 0]), min_outcomes=2)
    >>> cut.direction.tolist(), cut.threshold, round(cut.z, 3)   # between x = 1 and x = 2: shares 0 and 1
    ([1.0, 0.0], 1.5, 4.0)
    """
    points = np.asarray(points, dtype=np.float64)
    goals = np.asarray(goals, dtype=np.float64)
    others = np.asarray(others, dtype=np.float64)
    total_goals, total = goals.sum(), goals.sum() + others.sum()
    if total_goals == 0 or total_goals == total:
        return None
    pooled = total_goals / total
    best: GoalCut | None = None
    for direction in cut_directions(points.shape[1]):
        z_of = points @ direction
        order = np.argsort(z_of, kind="stable")
        projected = z_of[order]
        goals_low = np.cumsum(goals[order])
        n_low = np.cumsum(goals[order] + others[order])
        n_high = total - n_low
        # A threshold can only fall between two distinct projections.
        distinct = np.append(np.diff(projected) > 0, False)
        allowed = distinct & (n_low >= min_outcomes) & (n_high >= min_outcomes)
        if not allowed.any():
            continue
        share_low = goals_low / np.maximum(n_low, 1)
        share_high = (total_goals - goals_low) / np.maximum(n_high, 1)
        spread = np.sqrt(pooled * (1.0 - pooled) * (1.0 / np.maximum(n_low, 1) + 1.0 / np.maximum(n_high, 1)))
        z = np.where(allowed, np.abs(share_low - share_high) / spread, -np.inf)
        i = int(np.argmax(z))
        if best is None or z[i] > best.z:
            best = GoalCut(direction, float(0.5 * (projected[i] + projected[i + 1])), float(z[i]))
    return best

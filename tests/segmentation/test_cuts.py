"""Policy B's oblique cut (beyond the paper): the threshold that best separates goal outcomes."""

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from issrl.segmentation.cuts import best_goal_cut, cut_directions


def test_a_goal_share_that_follows_a_difference_is_cut_along_it():
    # Goals where x0 - x1 > 0 (an alignment error of two image positions), whatever x0 alone is.
    # No axis separates them: along x0 the goal-leading points span the same range as the rest.
    points = np.array([[0.0, 0.5], [0.5, 1.0], [1.0, 1.5], [0.5, 0.0], [1.0, 0.5], [1.5, 1.0]])
    goals = np.array([0, 0, 0, 3, 3, 3])
    others = np.array([3, 3, 3, 0, 0, 0])
    cut = best_goal_cut(points, goals, others, min_outcomes=3)
    assert cut.direction.tolist() == [1.0, -1.0]
    assert cut.threshold == pytest.approx(0.0)  # midway between -0.5 and 0.5
    # By hand: 9 and 9 outcomes with shares 0 and 1, pooled 0.5: z = 1 / sqrt(0.25 (2 / 9)) = 4.243.
    assert cut.z == pytest.approx(1.0 / np.sqrt(0.25 * 2.0 / 9.0))
    assert cut.beyond(points).tolist() == [False, False, False, True, True, True]


def test_no_cut_without_both_outcomes_or_without_support_on_both_sides():
    points = np.array([[0.0], [1.0], [2.0]])
    assert best_goal_cut(points, np.array([0, 0, 0]), np.array([1, 2, 3]), min_outcomes=1) is None
    assert best_goal_cut(points, np.array([1, 1, 1]), np.array([0, 0, 0]), min_outcomes=1) is None
    # Six outcomes in all cannot leave four on each side.
    assert best_goal_cut(points, np.array([0, 1, 1]), np.array([2, 1, 1]), min_outcomes=4) is None


def test_tied_points_are_never_divided():
    # Two data at one place cannot fall on either side of a threshold.
    points = np.array([[0.0], [0.0], [1.0]])
    cut = best_goal_cut(points, np.array([2, 0, 0]), np.array([0, 2, 2]), min_outcomes=1)
    assert cut.threshold == pytest.approx(0.5)


def _brute_force_best_z(points, goals, others, min_outcomes):
    best = -np.inf
    total_g, total = goals.sum(), goals.sum() + others.sum()
    p = total_g / total
    for direction in cut_directions(points.shape[1]):
        z_of = points @ direction
        for threshold in np.unique(z_of)[:-1]:
            low = z_of <= threshold
            n1, n2 = (goals + others)[low].sum(), (goals + others)[~low].sum()
            if n1 < min_outcomes or n2 < min_outcomes:
                continue
            g1 = goals[low].sum()
            z = abs(g1 / n1 - (total_g - g1) / n2) / np.sqrt(p * (1 - p) * (1 / n1 + 1 / n2))
            best = max(best, z)
    return best


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(4, 25), dim=st.integers(1, 3))
def test_the_cut_is_the_best_threshold_of_every_candidate_direction(seed, n, dim):
    rng = np.random.default_rng(seed)
    points = rng.integers(0, 4, size=(n, dim)).astype(float)  # ties on purpose
    goals, others = rng.integers(0, 4, size=n), rng.integers(0, 4, size=n)
    cut = best_goal_cut(points, goals, others, min_outcomes=2)
    best = _brute_force_best_z(points, goals, others, 2) if 0 < goals.sum() < goals.sum() + others.sum() else -np.inf
    if cut is None:
        assert best == -np.inf
    else:
        assert cut.z == pytest.approx(best)
        side = cut.beyond(points)
        assert side.any() and not side.all()


def test_the_candidate_directions_are_the_axes_and_every_difference():
    directions = cut_directions(5)
    assert len(directions) == 5 + 10
    pairs = {(int(np.flatnonzero(d > 0)[0]), int(np.flatnonzero(d < 0)[0])) for d in directions[5:]}
    assert pairs == set(itertools.combinations(range(5), 2))

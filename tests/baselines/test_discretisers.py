"""The fixed state spaces: the predecessor's 319 states checked by hand, and the uniform grid."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from issrl.baselines import SOCCER_UNIFORM_BOUNDS, Grid319, UniformGrid

GRID = Grid319()


@pytest.mark.parametrize(
    ("features", "ball_state", "goal_state"),
    [
        # Ball centred and small; goal centred, medium, frontal: ball 3*1+0, goal 9*1+3*1+1.
        ((0.0, 0.10, 0.0, 0.30, 0.0), 3, 13),
        # Ball left and large; goal right, small, seen from its left (orientation > 0.01).
        ((-0.5, 0.31, 0.6, 0.20, 0.02), 2, 18 + 0 + 2),
        # Ball exactly at the centre band's right edge counts as right, medium (0.17 is medium).
        ((1.0 / 3.0, 0.17, -0.9, 0.50, -0.02), 7, 0 + 6 + 0),
        # Lost ball on the left, lost goal on the right (the features read -2 and +2).
        ((-2.0, 0.0, 2.0, 0.0, 0.0), 9, 28),
        ((2.0, 0.0, -2.0, 0.0, 0.0), 10, 27),
    ],
)
def test_grid319_maps_hand_checked_points(features, ball_state, goal_state):
    assert GRID.ball_state(features[0], features[1]) == ball_state
    assert GRID.goal_state(*features[2:]) == goal_state
    assert GRID.state(np.array(features)) == ball_state * 29 + goal_state


def test_grid319_has_11_ball_and_29_goal_states_319_in_all():
    visible = np.linspace(-0.9, 0.9, 3)
    ball = {GRID.ball_state(x, size) for x in (*visible, -2.0, 2.0) for size in (0.1, 0.2, 0.31)}
    goal = {GRID.goal_state(x, size, o) for x in (*visible, -2.0, 2.0) for size in (0.2, 0.3, 0.5) for o in (-0.1, 0, 0.1)}
    assert ball == set(range(11)) and goal == set(range(29))
    assert GRID.n_states == 319 == len(ball) * len(goal)


@given(st.lists(st.floats(-2.0, 2.0, allow_nan=False), min_size=5, max_size=5))
def test_grid319_states_lie_in_range(features):
    assert 0 <= GRID.state(np.array(features)) < 319


@pytest.mark.parametrize("bad", [np.array([0.0, np.nan, 0.0, 0.0, 0.0]), np.zeros(4)])
def test_grid319_refuses_bad_observations(bad):
    with pytest.raises(ValueError, match="observation"):
        GRID.state(bad)


def test_uniform_grid_cells_by_hand():
    grid = UniformGrid(low=(0.0, 0.0), high=(1.0, 1.0), bins=2)
    assert grid.n_states == 4
    assert grid.state(np.array([0.2, 0.7])) == 1  # digits (0, 1) in base 2
    assert grid.state(np.array([0.9, 0.1])) == 2
    assert grid.state(np.array([-5.0, 5.0])) == 1  # outside the box: the end bins


def test_soccer_uniform_grid_keeps_lost_objects_apart():
    grid = UniformGrid(*SOCCER_UNIFORM_BOUNDS, bins=5)
    assert grid.n_states == 3125
    lost_left = grid.state(np.array([-2.0, 0.0, 0.0, 0.3, 0.0]))
    left_edge = grid.state(np.array([-0.95, 0.1, 0.0, 0.3, 0.0]))
    assert lost_left // 625 == 0 and left_edge // 625 == 1


@given(st.integers(1, 6), st.lists(st.floats(-10, 10, allow_nan=False), min_size=3, max_size=3))
def test_uniform_grid_states_lie_in_range(bins, point):
    grid = UniformGrid(low=(-1.0, 0.0, 2.0), high=(1.0, 1.0, 3.0), bins=bins)
    assert 0 <= grid.state(np.array(point)) < bins**3


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"bins": 0}, "bins=0"),
        ({"low": (0.0, 1.0), "high": (1.0, 1.0)}, "exceed"),
        ({"low": (0.0,), "high": (1.0, 2.0)}, "one length"),
    ],
)
def test_uniform_grid_refuses_bad_settings(kwargs, message):
    settings = {"low": (0.0, 0.0), "high": (1.0, 1.0), "bins": 3, **kwargs}
    with pytest.raises(ValueError, match=message):
        UniformGrid(**settings)

"""The fixed state spaces: the predecessor's 319 states checked by hand, and the uniform grid."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from issrl.baselines import SOCCER_UNIFORM_BOUNDS, Grid319, PositionGrid, UniformGrid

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


def test_controller_partition_states_are_the_controllers_choices_by_hand():
    from issrl.baselines import ControllerPartition
    from issrl.envs.car import Primitive
    from issrl.envs.reactive import FeatureController

    partition = ControllerPartition(FeatureController(), n_states=len(Primitive))
    # Ball lost on the right (x = +2, size 0): turn toward it, FORWARD_RIGHT.
    assert partition.state(np.array([2.0, 0.0, 0.1, 0.3, 0.0])) == int(Primitive.FORWARD_RIGHT)
    # Ball dead ahead and large, goal right behind it (e = 0): push straight on, FORWARD.
    assert partition.state(np.array([0.0, 0.35, 0.0, 0.5, 0.0])) == int(Primitive.FORWARD)
    # Ball close (size 0.35) with the goal far to its right (e = 0.8 > 0.4): back away, BACKWARD_LEFT.
    assert partition.state(np.array([-0.4, 0.35, 0.4, 0.5, 0.0])) == int(Primitive.BACKWARD_LEFT)
    assert partition.n_states == 7


def test_controller_partition_refuses_a_choice_outside_its_states():
    from issrl.baselines import ControllerPartition

    partition = ControllerPartition(lambda observation: 3, n_states=2)
    with pytest.raises(ValueError, match="chose 3"):
        partition.state(np.zeros(5))
    with pytest.raises(ValueError, match="n_states=0"):
        ControllerPartition(lambda observation: 0, n_states=0)


@pytest.mark.parametrize(
    ("features", "state"),
    [
        # Ball lost to the left / right (size 0), whatever the goal does.
        ((-2.0, 0.0, 0.1, 0.3, 0.0), 0),
        ((2.0, 0.0, -2.0, 0.0, 0.0), 1),
        # Ball left (i = 0), far; goal centre (j = 1): 2 + 2 * 1 + 0.
        ((-0.5, 0.1, 0.0, 0.3, 0.0), 4),
        # Ball centre (i = 1), near (0.35 > 0.3); goal right (j = 2): 2 + 2 * 5 + 1.
        ((0.0, 0.35, 0.6, 0.4, 0.02), 13),
        # On the edges: ball x = 1/3 and goal x = 0.4 fall in the lower bins, size 0.3 is far.
        ((1.0 / 3.0, 0.3, 0.4, 0.2, 0.0), 2 + 2 * 4 + 0),
        # Goal lost to the right (x = +2): the right bin; ball right and near: 2 + 2 * 8 + 1.
        ((0.9, 0.4, 2.0, 0.0, 0.0), 19),
    ],
)
def test_position_grid_maps_hand_checked_points(features, state):
    assert PositionGrid().state(np.array(features)) == state


@given(st.lists(st.floats(-3, 3, allow_nan=False), min_size=5, max_size=5))
def test_position_grid_reads_neither_the_goal_size_nor_its_orientation(point):
    grid = PositionGrid()
    other = np.array(point)
    other[3:] = (0.7, -0.2)
    assert 0 <= grid.state(np.array(point)) < grid.n_states == 20
    assert grid.state(np.array(point)) == grid.state(other)

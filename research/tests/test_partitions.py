"""The swap experiments' partitions: a controller's choices, and twenty cells of three features."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from research.partitions import ControllerPartition, PositionGrid


def test_controller_partition_states_are_the_controllers_choices_by_hand():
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

"""Dubins paths used by the scripted controller."""

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from issrl.envs.dubins import dubins_paths

poses = st.tuples(st.floats(-2, 2), st.floats(-2, 2), st.floats(-math.pi, math.pi))


def test_straight_ahead_is_a_straight_line():
    best = dubins_paths((0.0, 0.0, 0.0), (2.0, 0.0, 0.0), 0.5)[0]
    assert best.length == pytest.approx(2.0)


def test_a_u_turn_is_half_a_circle_each_side():
    # From heading east to heading west one diameter to the left: one half circle, length pi r.
    best = dubins_paths((0.0, 0.0, 0.0), (0.0, 1.0, math.pi), 0.5)[0]
    assert best.length == pytest.approx(math.pi * 0.5)


@given(start=poses, goal=poses)
def test_shortest_path_exists_and_samples_end_at_the_goal(start, goal):
    paths = dubins_paths(start, goal, 0.4)
    assert paths, "a Dubins path always exists"
    best = paths[0]
    assert best.length >= math.hypot(goal[0] - start[0], goal[1] - start[1]) - 1e-9
    end = best.sample(*start, 0.4, spacing=0.05)[-1]
    assert end[:2] == pytest.approx(goal[:2], abs=1e-6)

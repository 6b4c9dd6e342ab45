"""The hand-written reactive shooter: a function of the five features alone."""

import dataclasses

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from issrl.envs.car import Primitive
from issrl.envs.reactive import FeatureController
from issrl.envs.soccer import LOST_POSITION


def test_it_holds_nothing_but_numbers_and_reads_only_the_observation():
    controller = FeatureController()
    # No environment, no memory: every field is one of its float settings, and it is frozen.
    assert all(isinstance(getattr(controller, f.name), float) for f in dataclasses.fields(controller))
    assert set(vars(controller)) == {f.name for f in dataclasses.fields(controller)}
    observation = np.array([0.3, 0.1, -0.2, 0.2, 0.05], dtype=np.float32)
    assert len({controller(observation) for _ in range(5)}) == 1


def test_rules_by_hand():
    act = FeatureController()
    # Ball lost on the right: turn right to find it.
    assert act(np.array([LOST_POSITION, 0.0, 0.1, 0.2, 0.0])) == Primitive.FORWARD_RIGHT
    # Ball and goal lined up in the middle of the image: straight on.
    assert act(np.array([0.0, 0.1, 0.0, 0.2, 0.0])) == Primitive.FORWARD
    # Far ball (size 0.05), goal to the right of it (e = 0.2): the gain is 6 - 3 * 0.05 / 0.31 = 5.52,
    # so the ball is wanted at 5.52 * 0.2 = 1.10, capped at 0.7; a ball at x = 0 lies left of that,
    # so steer left: the robot passes the ball on its left and comes round behind it.
    assert act(np.array([0.0, 0.05, 0.2, 0.2, 0.0])) == Primitive.FORWARD_LEFT
    # Close (size 0.32 > 0.3) and misaligned (e = 0.6 > 0.4): back away turning the nose right.
    assert act(np.array([-0.3, 0.32, 0.3, 0.2, 0.0])) == Primitive.BACKWARD_LEFT
    assert act(np.array([0.3, 0.32, -0.3, 0.2, 0.0])) == Primitive.BACKWARD_RIGHT
    # Goal lost on the left while the ball is far: e = -1, pass the ball on its right.
    assert act(np.array([0.0, 0.05, -LOST_POSITION, 0.0, 0.0])) == Primitive.FORWARD_RIGHT


@settings(max_examples=200, deadline=None)
@given(
    st.floats(-LOST_POSITION, LOST_POSITION), st.floats(0.0, 1.0), st.floats(-LOST_POSITION, LOST_POSITION),
    st.floats(0.0, 1.0), st.floats(-1.5, 1.5),
)
def test_every_observation_gets_a_primitive(ball_x, ball_size, goal_x, goal_size, orientation):
    action = FeatureController()(np.array([ball_x, ball_size, goal_x, goal_size, orientation]))
    assert 0 <= action < len(Primitive)

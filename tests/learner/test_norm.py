"""The norm's weights where the observation space gives no bounds: read from the first trial's data,
so that the learner's run does not depend on its inputs' units (issue 43)."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces
from hypothesis import given, settings
from hypothesis import strategies as st

from issrl.learner import ISSAgent, named_learner
from issrl.learner.facts import TaskFacts
from issrl.learner.norm import Norm, bounds_weights
from tests.tasks import PointRobot2D, UnboundedPoint


class Recorded(gym.Wrapper):
    """Keeps every observation the wrapped environment gave, trial by trial."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.trials: list[list[np.ndarray]] = []

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self.trials.append([np.asarray(obs, dtype=np.float64)])
        return obs, info

    def step(self, action):
        obs, *rest = self.env.step(action)
        self.trials[-1].append(np.asarray(obs, dtype=np.float64))
        return (obs, *rest)


def _rows(log) -> list[dict]:
    return [{k: v for k, v in row.items() if k != "wall_time_s"} for row in log.rows()]


# ---------------------------------------------------------------- by hand
def test_bounds_give_the_weights_unless_one_is_missing_or_float32_s_largest_number():
    assert bounds_weights(np.array([0.0, -1.0]), np.array([2.0, 3.0])).tolist() == [0.5, 0.25]
    largest = np.finfo(np.float32).max
    assert bounds_weights(np.array([-4.8, -largest], dtype=np.float32), np.array([4.8, largest], dtype=np.float32)) is None
    assert bounds_weights(np.array([0.0]), np.array([np.inf])) is None
    assert bounds_weights(np.array([1.0]), np.array([1.0])) is None  # an empty range is no scale


def test_each_weight_is_one_over_its_feature_s_range_once_it_has_one_by_hand():
    norm = Norm.for_space(None, np.full(3, -np.inf), np.full(3, np.inf))
    assert not norm.complete and norm.weights.tolist() == [0.0, 0.0, 0.0]
    assert not norm.learn([np.array([1.0, 2.0, 3.0])] * 2)  # nothing moved
    assert norm.learn([np.array([0.0, 2.0, 3.0]), np.array([4.0, 2.0, 3.0])])
    assert norm.weights.tolist() == [0.25, 0.0, 0.0] and norm.known.tolist() == [True, False, False]
    # The ranges run over every trial seen while a weight is unknown: 2 .. 2.5 for the second.
    assert norm.learn([np.array([9.0, 2.5, 3.0])])
    assert norm.weights.tolist() == [0.25, 2.0, 0.0]  # the first stays as it was read
    assert norm.learn([np.array([0.0, 0.0, -1.0])]) and norm.complete and norm.weights.tolist() == [0.25, 2.0, 0.25]
    assert not norm.learn([np.array([100.0, 100.0, 100.0])]) and norm.weights.tolist() == [0.25, 2.0, 0.25]


def test_given_weights_and_bounds_are_known_from_the_start():
    given = Norm.for_space((3.0, 4.0), np.full(2, -np.inf), np.full(2, np.inf))
    assert given.complete and given.weights.tolist() == [3.0, 4.0]
    bounded = Norm.for_space(None, np.zeros(2), np.array([2.0, 4.0]))
    assert bounded.complete and bounded.weights.tolist() == [0.5, 0.25]


def test_one_missing_bound_puts_every_weight_on_the_data():
    norm = Norm.for_space(None, np.array([0.0, -np.inf]), np.array([1.0, np.inf]))
    assert not norm.known.any()
    assert norm.learn([np.array([0.0, 0.0]), np.array([0.5, 4.0])]) and norm.weights.tolist() == [2.0, 0.25]


# ---------------------------------------------------------------- in the learner
def test_cartpole_trains_with_no_weights_read_from_its_first_trial():
    env = Recorded(gym.make("CartPole-v1"))
    agent = ISSAgent(env.observation_space, env.action_space, seed=0)
    agent.train(env, 3)
    first = np.array(env.trials[0])
    assert agent.norm_.complete
    np.testing.assert_array_equal(agent.norm_.weights, 1.0 / (first.max(axis=0) - first.min(axis=0)))
    np.testing.assert_array_equal(agent.states_.store.weights, agent.norm_.weights)


def test_a_bounded_space_keeps_its_bounds_weights():
    env = PointRobot2D()
    agent = ISSAgent(env.observation_space, env.action_space, seed=0)
    agent.train(env, 2)
    assert agent.norm_.complete and agent.norm_.weights.tolist() == [1.0, 1.0]


@settings(max_examples=4, deadline=None)
@given(st.integers(-12, 12), st.integers(-12, 12), st.sampled_from(["iss", "iss-persist-time"]))
def test_the_run_is_the_same_in_any_units(k0, k1, learner):
    # Powers of two scale exactly, so the weighted coordinates, and with them every choice, agree.
    runs = []
    for scale in ((1.0, 1.0), (2.0**k0, 2.0**k1)):
        env = UnboundedPoint(scale)
        agent = ISSAgent(env.observation_space, env.action_space, config=named_learner(learner), seed=3)
        runs.append((_rows(agent.train(env, 12)), agent.n_states, agent.n_data))
    assert runs[0] == runs[1]


def test_the_data_s_norm_is_saved_and_a_resumed_run_is_the_one_not_stopped(tmp_path):
    def fresh():
        env = UnboundedPoint((0.001, 500.0))
        return env, ISSAgent(env.observation_space, env.action_space, seed=1)

    env, straight = fresh()
    whole = _rows(straight.train(env, 8))
    env, first = fresh()
    head = _rows(first.train(env, 4))
    first.save(tmp_path / "model")
    loaded = ISSAgent.load(tmp_path / "model")
    assert loaded.norm_.known.tolist() == first.norm_.known.tolist() and loaded.norm_.weights.tolist() == first.norm_.weights.tolist()
    tail = _rows(loaded.train(env, 4))
    assert [r["success"] for r in head + tail] == [r["success"] for r in whole]
    assert loaded.norm_.weights.tolist() == straight.norm_.weights.tolist()


def test_a_saved_norm_that_does_not_fit_is_refused(tmp_path):
    env = UnboundedPoint()
    agent = ISSAgent(env.observation_space, env.action_space, seed=0)
    agent.train(env, 2)
    arrays, document = agent.learned_state()
    document["norm"]["weights"] = [1.0]
    with pytest.raises(ValueError, match="norm weights"):
        ISSAgent(env.observation_space, env.action_space, seed=0).restore_learned_state(arrays, document)


def test_given_weights_still_rule(tmp_path):
    env = UnboundedPoint()
    agent = ISSAgent(env.observation_space, env.action_space, task=TaskFacts(feature_weights=(2.0, 3.0)), seed=0)
    agent.train(env, 2)
    assert agent.norm_.weights.tolist() == [2.0, 3.0]

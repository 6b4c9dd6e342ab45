"""Fitted Q iteration with extremely randomised trees: a chain by hand, the ring buffer, the
tree-by-tree forest and its plain data, determinism, and a short learning run."""

import json

import numpy as np
import pytest
from gymnasium import spaces
from sklearn.ensemble import ExtraTreesRegressor

from issrl.baselines import FittedQAgent
from issrl.baselines.fitted_q import Forest, Transitions, fitted_q_iteration, q_table
from issrl.persistence import read_npz, write_npz
from tests.tasks import Corridor, PointRobot2D


def _chain() -> Transitions:
    # States 0, 1, 2 on a line; primitive 0 stays (reward 0), primitive 1 moves right; right
    # from 2 ends the trial with reward 1. Every (state, primitive) pair twice.
    s = np.array([[0.0], [0.0], [1.0], [1.0], [2.0], [2.0]] * 2)
    a = np.array([0, 1] * 6)
    s_next = np.where(a[:, None] == 1, s + 1.0, s)
    terminal = (s[:, 0] == 2.0) & (a == 1)
    return Transitions(s, a, terminal.astype(float), s_next, terminal)


def _trees() -> ExtraTreesRegressor:
    # Fully grown trees fit distinct inputs exactly, so each iteration is the exact Bellman backup.
    return ExtraTreesRegressor(n_estimators=5, min_samples_leaf=1, random_state=0)


def test_fitted_q_iteration_reaches_the_chain_values_by_hand():
    # gamma 0.9. Q1: Q(2, right) = 1. Q2: Q(2, stay) = 0.9 Q1(2) = 0.9, Q(1, right) = 0.9.
    # Q3: Q(1, stay) = 0.81, Q(0, right) = 0.81. Q4: Q(0, stay) = 0.729; then nothing changes.
    batch = _chain()
    states = np.array([[0.0], [1.0], [2.0]])
    exact = np.array([[0.729, 0.81], [0.81, 0.9], [0.9, 1.0]])
    after_3 = fitted_q_iteration(batch, 2, 0.9, 3, _trees)
    np.testing.assert_allclose(q_table(after_3, states, 2), [[0.0, 0.81], [0.81, 0.9], [0.9, 1.0]], atol=1e-6)
    np.testing.assert_allclose(q_table(fitted_q_iteration(batch, 2, 0.9, 10, _trees), states, 2), exact, atol=1e-6)
    # Continuing from a model adds its iterations: 3 + 1 = 4 reach the fixed point.
    np.testing.assert_allclose(q_table(fitted_q_iteration(batch, 2, 0.9, 1, _trees, after_3), states, 2), exact, atol=1e-6)
    assert fitted_q_iteration(batch, 2, 0.9, 0, _trees, after_3) is after_3


def test_the_ring_buffer_keeps_the_newest_steps_oldest_first():
    # The corridor walks 0.25 -> 3.25 in six steps of 0.5; a buffer of 4 keeps the last four.
    env = Corridor()
    agent = FittedQAgent(env.observation_space, env.action_space, capacity=4, success_when="terminated")
    log = agent.train(env, 1)
    assert log.steps == [6] and log.success == [True] and agent.n_data == 4
    batch = agent.transitions()
    np.testing.assert_allclose(batch.s[:, 0], [1.25, 1.75, 2.25, 2.75])
    np.testing.assert_allclose(batch.s_next[:, 0], [1.75, 2.25, 2.75, 3.25])
    assert batch.terminal.tolist() == [False, False, False, True] and batch.r.tolist() == [0.0, 0.0, 0.0, 1.0]


def test_the_forest_tree_by_tree_predicts_the_regressors_floats_and_survives_plain_data(tmp_path):
    rng = np.random.default_rng(0)
    rows = rng.random((300, 4)).astype(np.float32)
    regressor = ExtraTreesRegressor(n_estimators=5, min_samples_leaf=3, random_state=1).fit(rows, rows[:, 0] - rows[:, 2])
    forest = Forest.of(regressor)
    query = rng.random((50, 4)).astype(np.float32)
    np.testing.assert_array_equal(forest.predict(query), regressor.predict(query))
    arrays, document = forest.arrays()
    write_npz(tmp_path / "forest.npz", arrays)  # no pickle, no object arrays
    again = Forest.from_arrays(read_npz(tmp_path / "forest.npz"), json.loads(json.dumps(document)))
    np.testing.assert_array_equal(again.predict(query), regressor.predict(query))
    assert again.node_count == forest.node_count == sum(e.tree_.node_count for e in regressor.estimators_)


def test_q_values_equal_the_q_table_of_the_model():
    env = PointRobot2D()
    agent = FittedQAgent(env.observation_space, env.action_space, refit_every=2, iterations=2, seed=3)
    agent.train(env, 2)
    assert agent.refits_ == 1 and agent.size > 0
    for point in ([0.1, 0.2], [0.9, 0.85], [0.5, 0.5]):
        np.testing.assert_array_equal(agent.q_values(np.array(point)), q_table(agent.model_, np.array([point]), 5)[0])


def test_the_failure_reward_is_added_where_a_trial_ends_without_the_goal():
    env = Corridor()
    agent = FittedQAgent(env.observation_space, env.action_space, failure_reward=-1.0)  # success: a positive reward
    agent.train(env, 1)
    assert agent.transitions().r[-1] == 1.0  # the goal pays +1 and is no failure
    agent = FittedQAgent(env.observation_space, env.action_space, failure_reward=-1.0, success_when="terminated")
    env_no_reward = Corridor(length=1.0)  # the trial ends at the first step with reward 1
    agent.train(env_no_reward, 1)
    assert agent.transitions().r.tolist() == [1.0]


def test_same_seed_same_run():
    runs = []
    for _ in range(2):
        env = PointRobot2D()
        agent = FittedQAgent(env.observation_space, env.action_space, refit_every=3, iterations=2, seed=7)
        log = agent.train(env, 7)
        runs.append((log.steps, agent.q_values(np.array([0.4, 0.6])).tolist()))
    assert runs[0] == runs[1]


def test_learns_the_shortest_walk_down_a_corridor():
    # Forward or back by 0.5 from 0.25; the goal at x >= 3 is six steps forward. Random play
    # (the first 5 trials, before any refit) takes many more steps or never arrives; after the
    # refits every trial walks straight there.
    env = Corridor(n_actions=2, max_steps=40)
    agent = FittedQAgent(env.observation_space, env.action_space, refit_every=5, iterations=10, epsilon=0.0,
                         gamma=0.9, success_when="terminated", seed=0)
    log = agent.train(env, 30)
    assert np.mean(log.steps[:5]) > 12
    assert log.success[-10:] == [True] * 10 and log.steps[-10:] == [6] * 10


@pytest.mark.parametrize(
    ("settings", "message"),
    [({"refit_every": 0}, "refit_every=0"), ({"iterations": 1.5}, "iterations=1.5"), ({"capacity": -1}, "capacity=-1"),
     ({"gamma": 1.5}, "gamma=1.5"), ({"epsilon": -0.1}, "epsilon=-0.1"), ({"success_when": "x"}, "success_when='x'")],
)
def test_bad_settings_are_refused_by_name(settings, message):
    with pytest.raises(ValueError, match=message):
        FittedQAgent(spaces.Box(0, 1, (2,)), spaces.Discrete(2), **settings)


def test_spaces_it_cannot_use_are_refused():
    with pytest.raises(TypeError, match="Discrete"):
        FittedQAgent(spaces.Box(0, 1, (2,)), spaces.Box(0, 1, (1,)))
    with pytest.raises(TypeError, match="one-dimensional"):
        FittedQAgent(spaces.Box(0, 1, (2, 2)), spaces.Discrete(2))

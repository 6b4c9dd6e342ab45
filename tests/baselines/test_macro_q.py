"""Tabular Q-learning with macro actions: eq. 1 once per action, by hand, and learning on a small task."""

import numpy as np
import pytest

from issrl.baselines import MacroQAgent, UniformGrid
from issrl.experiments.contenders import TASKS, build_learner
from tests.tasks import Corridor, PointRobot2D


def test_one_update_per_macro_action_by_hand():
    # Corridor: x from 0.25 by +0.5 a step; bins of width 1 on [0, 4]; goal at x >= 3 (bin 3).
    # Each action lasts two steps (one bin). Eq. 1 with alpha 0.25, gamma 0.95, Q = 0 before:
    # Q(0) = Q(1) = 0.25 (-0.1 + 0.95 * 0) = -0.025, then the goal: Q(2) = 0.25 * 1 = 0.25.
    env = Corridor()
    agent = MacroQAgent(UniformGrid(low=(0.0,), high=(4.0,), bins=4), env.action_space, seed=0, epsilon=0.0)
    log = agent.train(env, 1)
    assert log.success == [True] and log.steps == [6]
    np.testing.assert_allclose(agent.q_[:, 0], [-0.025, -0.025, 0.25, 0.0])
    assert agent.size == 4  # every bin was visited


def test_the_step_cap_ends_an_action_that_never_leaves_its_state():
    # One bin for the whole corridor: the action is cut after 3 steps and bootstraps on itself.
    env = Corridor(step=0.1, max_steps=10)
    agent = MacroQAgent(UniformGrid(low=(0.0,), high=(4.0,), bins=1), env.action_space, seed=0, epsilon=0.0,
                        max_macro_steps=3, failure_reward=None)
    agent.train(env, 1)
    # Four actions (3 + 3 + 3 + 1 steps, the last truncated), each -0.1 + 0.95 Q(s) from the current Q.
    q = 0.0
    for _ in range(4):
        q = 0.75 * q + 0.25 * (-0.1 + 0.95 * q)
    assert agent.q_[0, 0] == pytest.approx(q)


def test_same_seed_same_q_table():
    tables = []
    for _ in range(2):
        env = PointRobot2D()
        agent = MacroQAgent(UniformGrid(low=(0.0, 0.0), high=(1.0, 1.0), bins=5), env.action_space, seed=3)
        agent.train(env, 20)
        tables.append(agent.q_.copy())
    np.testing.assert_array_equal(*tables)


def test_learns_the_point_task_on_a_grid():
    # "stay" or a wall holds the state: a short step cap keeps such actions from eating the trial.
    env = PointRobot2D()
    agent = MacroQAgent(UniformGrid(low=(0.0, 0.0), high=(1.0, 1.0), bins=5), env.action_space, seed=0,
                        failure_reward=None, max_macro_steps=10, success_when="terminated")
    log = agent.train(env, 200)
    success = np.array(log.success, dtype=float)
    assert success[:20].mean() <= 0.5
    assert success[-50:].mean() >= 0.85


def test_bad_settings_are_refused():
    env = Corridor()
    grid = UniformGrid(low=(0.0,), high=(4.0,), bins=4)
    with pytest.raises(ValueError, match="epsilon=1.5"):
        MacroQAgent(grid, env.action_space, epsilon=1.5)
    with pytest.raises(ValueError, match="success_when='sometimes'"):
        MacroQAgent(grid, env.action_space, success_when="sometimes")
    with pytest.raises(ValueError, match="trials=-1"):
        MacroQAgent(grid, env.action_space).train(env, -1)


@pytest.mark.slow
def test_grid319_learns_the_easy_shots():
    # The predecessor's state space with the learner's Q-learning settings (as `issrl compare`
    # builds it): about 13 % of the first 100 easy starts score, 89 % of trials 500-600 (seed 0).
    task = TASKS["soccer-easy"]
    env = task.make_env()
    agent = build_learner("grid319", task, env, seed=0)
    success = np.array(agent.train(env, 600).success, dtype=float)
    assert success[:100].mean() <= 0.3
    assert success[-100:].mean() >= 0.7

"""The learner's loop over a fixed partition (the tabular baselines' strategy), and the action
rules that every state space shares: the step cap, a cut primitive going on, policy B's credit."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from issrl.baselines import UniformGrid
from issrl.experiments.contenders import TASKS, build_learner
from issrl.learner import (
    ActionsConfig, FixedGridConfig, ISSAgent, ISSConfig, LostObjects, PaperRewards, Persist, ValuesConfig,
)
from tests.tasks import Corridor, PointRobot2D


def on_grid(env, grid, seed=0, *, epsilon=0.1, failure=-1.0, max_macro_steps=60, replay_backward=True, margin=None):
    """The learner over a fixed grid with section 6's rewards at gamma 0.95; with `margin`, a cut
    primitive that moved at all goes on (`Persist`)."""
    config = ISSConfig(
        states=FixedGridConfig(grid),
        values=ValuesConfig(rewards=PaperRewards(gamma=0.95, failure=failure), replay_backward=replay_backward),
        actions=ActionsConfig(epsilon=epsilon, max_macro_steps=max_macro_steps,
                              persist=None if margin is None else Persist(margin=margin, moved=0.0)),
    )
    return ISSAgent(env.observation_space, env.action_space, config=config, seed=seed)


def test_one_update_per_macro_action_by_hand():
    # Corridor: x from 0.25 by +0.5 a step; bins of width 1 on [0, 4]; goal at x >= 3 (bin 3).
    # Each action lasts two steps (one bin). Eq. 1 with alpha 0.25, gamma 0.95, Q = 0 before:
    # Q(0) = Q(1) = 0.25 (-0.1 + 0.95 * 0) = -0.025, then the goal: Q(2) = 0.25 * 1 = 0.25
    # (the paper's single update; the defaults' backward replay would update each again).
    env = Corridor()
    agent = on_grid(env, UniformGrid(low=(0.0,), high=(4.0,), bins=4), epsilon=0.0, replay_backward=False)
    log = agent.train(env, 1)
    assert log.success == [True] and log.steps == [6]
    np.testing.assert_allclose(agent.q_[:, 0], [-0.025, -0.025, 0.25, 0.0])
    assert agent.size == 4 and log.n_states == [4]  # every bin was visited
    assert agent.q_.shape == (4, env.action_space.n)  # no target columns in the primitive mode


def test_the_step_cap_ends_an_action_that_never_leaves_its_state():
    # One bin for the whole corridor: the action is cut after 3 steps and bootstraps on itself.
    env = Corridor(step=0.1, max_steps=10)
    agent = on_grid(env, UniformGrid(low=(0.0,), high=(4.0,), bins=1), epsilon=0.0, max_macro_steps=3,
                    failure=None, replay_backward=False)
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
        agent = on_grid(env, UniformGrid(low=(0.0, 0.0), high=(1.0, 1.0), bins=5), seed=3)
        agent.train(env, 20)
        tables.append(agent.q_.copy())
    np.testing.assert_array_equal(*tables)


def test_learns_the_point_task_on_a_grid():
    # "stay" or a wall holds the state: a short step cap keeps such actions from eating the trial.
    env = PointRobot2D()
    agent = on_grid(env, UniformGrid(low=(0.0, 0.0), high=(1.0, 1.0), bins=5), failure=None, max_macro_steps=10)
    success = np.array(agent.train(env, 200).success, dtype=float)
    assert success[:20].mean() <= 0.5
    assert success[-50:].mean() >= 0.85


def test_bad_settings_are_refused():
    env = Corridor()
    grid = UniformGrid(low=(0.0,), high=(4.0,), bins=4)
    with pytest.raises(ValueError, match="epsilon=1.5"):
        on_grid(env, grid, epsilon=1.5)
    with pytest.raises(ValueError, match="trials=-1"):
        on_grid(env, grid).train(env, -1)
    with pytest.raises(ValueError, match="actions.mode='paper'.*'fixed-grid'"):
        ISSConfig(states=FixedGridConfig(grid), actions=ActionsConfig(mode="paper"))
    with pytest.raises(TypeError, match="is not saved"):
        agent = on_grid(env, grid)
        agent.train(env, 1)
        agent.save("unused")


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


@given(
    st.lists(st.floats(-3.0, 3.0), min_size=5, max_size=5),
    st.lists(st.floats(-3.0, 3.0), min_size=5, max_size=5),
    st.sampled_from([(), (0,), (0, 2), (4, 1, 3)]),
    st.sampled_from([0.5, 1.5, 2.0]),
)
def test_lost_objects_changed_is_comparing_the_flags(before, after, features, threshold):
    lost = LostObjects(features, threshold)
    s, s_next = np.array(before), np.array(after)
    assert lost.changed(s, s_next) == (lost(s) != lost(s_next))
    assert not lost.changed(s, s)


def test_a_cut_margin_lets_a_primitive_outlast_the_step_cap():
    # One state for the whole corridor, two primitives, a cap of 3 steps; forward reaches the goal
    # in 28 steps (0.25 to 3.05 by 0.1). A fresh choice at every cut alternates the two (the one
    # just updated falls a hair below the other), so the robot never gets there in 20 trials;
    # with the margin forward goes on past its cuts and scores from the second trial on.
    results = {}
    for margin in (None, 0.1):
        env = Corridor(step=0.1, n_actions=2, max_steps=60)
        agent = on_grid(env, UniformGrid(low=(0.0,), high=(4.0,), bins=1), epsilon=0.0, max_macro_steps=3,
                        failure=None, margin=margin)
        results[margin] = agent.train(env, 20)
    assert not any(results[None].success)
    assert all(results[0.1].success[1:]) and set(results[0.1].steps[1:]) == {28}


def test_the_greedy_policy_goes_on_past_a_cut_as_training_did():
    env = Corridor(step=0.1, n_actions=2, max_steps=60)
    agent = on_grid(env, UniformGrid(low=(0.0,), high=(4.0,), bins=1), epsilon=0.0, max_macro_steps=3,
                    failure=None, margin=0.1)
    agent.train(env, 5)
    obs, _ = env.reset()
    agent.reset_policy()
    actions = []
    for _ in range(28):
        actions.append(agent.act(obs))
        obs, *_ = env.step(actions[-1])
    assert actions == [0] * 28 and obs[0] >= 3.0


def test_a_cut_primitive_that_left_the_output_where_it_was_stops_whatever_the_margin():
    # At the corridor's wall (x = 0) backward moves nothing. It starts (the higher value), is cut
    # after 3 steps without having moved the output, and the fresh choice takes forward (Q(1) is
    # then 0.25 (-0.1) = -0.025 < Q(0) = -0.02), which moves and goes on past every cut: the goal
    # (x >= 3) after 3 + 30 steps. Going on by the margin alone would back into the wall all trial.
    env = Corridor(step=0.1, start=0.0, n_actions=2, max_steps=60)
    agent = on_grid(env, UniformGrid(low=(0.0,), high=(4.0,), bins=1), epsilon=0.0, max_macro_steps=3,
                    failure=None, margin=10.0)
    agent.train(env, 0)
    agent.values_.q[0] = [-0.02, 0.0]
    log = agent.train(env, 1)
    assert log.success == [True] and log.steps == [33]


def test_policy_b_credits_the_data_of_the_action_that_reached_the_goal():
    # One forward primitive cut every 3 steps: a shot of 28 steps is 10 actions in one state, and
    # only the last action's data saw the goal (our reading of 4.2).
    env = Corridor(step=0.1, n_actions=1, max_steps=60)
    config = ISSConfig.from_dict({"states": {"split_by": ["reward"]}, "actions": {"max_macro_steps": 3}})
    agent = ISSAgent(env.observation_space, env.action_space, config=config, seed=0)
    assert agent.train(env, 1).success == [True]
    store = agent.states_.store
    goals, others = store.goal_count[: store.n], store.other_count[: store.n]
    assert 0 < np.count_nonzero(goals) <= 3 < store.n and np.count_nonzero(others) == store.n - np.count_nonzero(goals)

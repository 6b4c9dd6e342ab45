"""States from the returns (`issrl.learner.return_grid`, `ISSConfig.grid_after`): the record's
returns by hand, the grid a known case gives, the values afresh, resume, a short run that learns."""

from dataclasses import replace

import gymnasium as gym
from gymnasium.spaces import Box
from gymnasium.wrappers import TransformObservation
import numpy as np
import pytest

import issrl
from issrl.agent import ISSAgent, ISSConfig
from issrl.experiments.config import ShootConfig
from issrl.learner.return_grid import ReturnGrid
from tests.tasks import TwoExits

REWARDS = {"gamma": 0.5, "step_cost": 0.1, "goal_reward": 1.0, "failure_reward": -1.0}

TWO_EXITS = {"action_mode": "primitive", "discount": "per_step", "gamma": 0.95, "action_reward": 0.0,
             "goal_reward": 0.0, "time_cost": 0.1, "split_by": ("reward",)}
"""Costs per step and nothing at the goal: every return is negative, so an untried primitive's
`initial_q` of 0 is optimistic in every cell of the grid."""


def _trial(grid: ReturnGrid, xs: list[float], primitive: int, terminated: bool, success: bool) -> None:
    for x in xs:
        grid.observe(primitive, np.array([x]), np.array([x]), 0)
    grid.end_trial(terminated, success)


def test_each_recorded_step_gets_its_return_to_the_trial_s_end_by_hand():
    grid = ReturnGrid(1, 2, after=5, max_cells=4, **REWARDS)
    _trial(grid, [0.1, 0.2, 0.3], 0, terminated=True, success=True)
    # A goal: rewards -0.1, -0.1, -0.1 + 1; G2 = 0.9, G1 = -0.1 + 0.5 * 0.9, G0 = -0.1 + 0.5 * 0.35.
    _trial(grid, [0.4, 0.5], 1, terminated=True, success=False)
    # Out of play: G1 = -0.1 - 1, G0 = -0.1 + 0.5 * -1.1.
    _trial(grid, [0.6, 0.7], 0, terminated=False, success=False)
    # A time limit: endless acting, -0.1 / (1 - 0.5) = -0.2 past the end, so -0.2 at every step.
    saved = grid.arrays()
    assert np.allclose(saved["grid_returns"], [0.075, 0.35, 0.9, -0.65, -1.1, -0.2, -0.2])
    assert saved["grid_trial_of"].tolist() == [0, 0, 0, 1, 1, 2, 2]
    assert saved["grid_primitives"].tolist() == [0, 0, 0, 1, 1, 0, 0]
    assert grid.trials == 3 and grid.resegment(end_of_trial=True) is None  # 3 of 5 trials recorded


def test_the_grid_cuts_where_the_returns_differ_and_inherits_nothing():
    # Trials on the left (x < 0) reach the goal, those on the right go out of play: the returns
    # differ across x = 0 and nowhere else, so the grid is that one cut.
    grid = ReturnGrid(2, 2, after=40, max_cells=4, **REWARDS)
    rng = np.random.default_rng(0)
    for k in range(40):
        side = -1.0 if k % 2 else 1.0
        xs = side * rng.uniform(0.1, 1.0, size=5)
        for x, y in zip(xs, rng.uniform(-1.0, 1.0, size=5)):
            grid.observe(int(rng.integers(2)), np.array([x, y]), np.array([x, y]), 0)
        grid.end_trial(terminated=True, success=side < 0)
        t = grid.resegment(end_of_trial=True)
        assert (t is None) == (k < 39)
    assert not grid.cuts[1] and len(grid.cuts[0]) == 1 and -0.1 < grid.cuts[0][0] < 0.1
    assert t is not None and t.shape == (1, 2) and not t.any()  # the values start afresh (eq. 3)
    assert grid.built and grid.n_states == 2 and grid.size == 2
    assert grid.classify(np.array([-0.5, 0.0])) == 0 and grid.classify(np.array([0.5, 0.0])) == 1
    grid.observe(0, np.array([0.5, 0.0]), np.array([0.5, 0.0]), 1)
    assert len(grid.arrays()["grid_points"]) == 0  # nothing is recorded once the grid is built


def test_the_lost_objects_sides_are_cut_at_0_where_the_returns_leave_them_uncut():
    # The case above, with feature 1 read as a lost object's position (+-L by its side): the
    # returns do not differ across its sign, so `fit` leaves it uncut and the sides cut it at 0.
    # Feature 0, which the returns cut, keeps their cut alone.
    def build(sides: tuple[int, ...]) -> ReturnGrid:
        grid = ReturnGrid(2, 2, after=40, max_cells=4, **REWARDS, sides=sides)
        rng = np.random.default_rng(0)
        for k in range(40):
            side = -1.0 if k % 2 else 1.0
            for x, y in zip(side * rng.uniform(0.1, 1.0, size=5), rng.choice([-2.0, -0.3, 0.4, 2.0], size=5)):
                grid.observe(int(rng.integers(2)), np.array([x, y]), np.array([x, y]), 0)
            grid.end_trial(terminated=True, success=side < 0)
            grid.resegment(end_of_trial=True)
        return grid

    plain, sided = build(()), build((0, 1))
    assert plain.cuts[1] == [] and len(plain.cuts[0]) == 1
    assert sided.cuts == [plain.cuts[0], [0.0]] and sided.n_states == 4 and sided.size == 4
    assert sided.classify(np.array([-0.5, -2.0])) == 0 and sided.classify(np.array([-0.5, 0.4])) == 1
    assert sided.classify(np.array([0.5, -0.3])) == 2 and sided.classify(np.array([0.5, 2.0])) == 3
    with pytest.raises(ValueError, match=r"sides=\(2,\)"):
        ReturnGrid(2, 2, after=40, max_cells=4, **REWARDS, sides=(2,))


def test_with_sides_first_the_side_cells_are_the_states_from_the_first_trial():
    # The case above with sides_first: before any trial the states are the four side cells; at
    # the build the returns cut x near 0 and y keeps its side cut, the values afresh from four cells.
    grid = ReturnGrid(2, 2, after=40, max_cells=4, **REWARDS, sides=(0, 1), sides_first=True)
    assert grid.cuts == [[0.0], [0.0]] and grid.n_states == 4 and grid.size == 0 and not grid.built
    assert grid.classify(np.array([-0.5, 2.0])) == 1 and grid.classify(np.array([0.5, -2.0])) == 2
    rng = np.random.default_rng(0)
    for k in range(40):
        side = -1.0 if k % 2 else 1.0
        for x, y in zip(side * rng.uniform(0.1, 1.0, size=5), rng.choice([-2.0, -0.3, 0.4, 2.0], size=5)):
            s = np.array([x, y])
            grid.observe(int(rng.integers(2)), s, s, grid.classify(s))
        grid.end_trial(terminated=True, success=side < 0)
        counts = grid.resegment(end_of_trial=True)
    assert counts is not None and counts.shape == (4, 4) and not counts.any()  # afresh, from the four cells
    assert len(grid.cuts[0]) == 1 and 0.0 < abs(grid.cuts[0][0]) < 0.1 and grid.cuts[1] == [0.0]  # the returns' cut on x
    with pytest.raises(ValueError, match=r"sides_first=True needs sides"):
        ReturnGrid(2, 2, after=40, max_cells=4, **REWARDS, sides_first=True)


def test_a_short_run_learns_the_side_before_any_grid_with_sides_first():
    # TwoExits centred on 0, its position read as a lost object's (section 5: the sign is the
    # side): with the side cells from the first trial each side learns its own exit within 60
    # trials, where one cell until the grid (after 1,000 trials) scores one action's share.
    env = TransformObservation(TwoExits(), lambda x: x - 0.5, Box(-0.5, 0.5, shape=(1,), dtype=np.float32))
    sided = {**TWO_EXITS, "grid_after": 1000, "grid_lost_sides": True, "lost_position_features": (0,)}
    for seed in range(3):
        first = ISSAgent(env.observation_space, env.action_space, config=ISSConfig(**sided, grid_sides_first=True), seed=seed)
        later = ISSAgent(env.observation_space, env.action_space, config=ISSConfig(**sided), seed=seed)
        with_sides, one_cell = first.train(env, 60).success, later.train(env, 60).success
        assert first.n_states == 2 and later.n_states == 1 and not first.states_.built
        assert np.mean(with_sides[-30:]) >= 0.85 > 0.75 >= np.mean(one_cell[-30:])


def test_with_action_cuts_the_grid_drops_a_cut_across_which_the_return_only_shifts():
    # Left of x = 0 both primitives reach the goal, right of it primitive 1 does and 0 goes out of
    # play; above y = 0 every trial takes 6 more steps at 0.3 each, undiscounted (gamma 1), so the
    # return there is lower by the same amount whichever primitive. Each quadrant holds as many
    # trials of each primitive. `fit` cuts both; the action needs x alone.
    def build(action_cuts: bool) -> ReturnGrid:
        grid = ReturnGrid(2, 2, after=120, max_cells=4, gamma=1.0, step_cost=0.3, goal_reward=1.0,
                          failure_reward=-1.0, action_cuts=action_cuts)
        rng = np.random.default_rng(0)
        for k in range(120):
            x, y = rng.uniform(0.05, 1.0, size=2) * [(-1) ** k, (-1) ** (k // 2)]
            primitive = (k // 4) % 2
            for _ in range(2 + 6 * (y > 0)):
                grid.observe(primitive, np.array([x, y]), np.array([x, y]), 0)
            grid.end_trial(terminated=True, success=x < 0 or primitive == 1)
            grid.resegment(end_of_trial=True)
        return grid

    plain, needed = build(False), build(True)
    assert len(plain.cuts[0]) == 1 and len(plain.cuts[1]) == 1
    assert needed.cuts == [plain.cuts[0], []] and needed.n_states == 2 and abs(needed.cuts[0][0]) < 0.1


def test_a_short_run_learns_the_side_only_the_grid_can_tell():
    # One primitive everywhere scores only from the starts within 0.6 of its end: after 20 trials
    # in one cell the grid cuts the line, each cell tries both primitives afresh, and the learner
    # scores from nearly every start where the paper's one cell (no goal-share gap) does not.
    for seed in range(3):
        env = TwoExits()
        grid = ISSAgent(env.observation_space, env.action_space, config=ISSConfig(**TWO_EXITS, grid_after=20), seed=seed)
        one = ISSAgent(env.observation_space, env.action_space, config=ISSConfig(**TWO_EXITS), seed=seed)
        with_grid, without = grid.train(env, 80).success, one.train(env, 80).success
        assert isinstance(grid.states_, ReturnGrid) and grid.states_.built and grid.n_states >= 2
        assert np.mean(with_grid[-30:]) >= 0.85 > 0.75 >= np.mean(without[-30:])


def test_a_run_resumes_exactly_across_the_grid_s_build(tmp_path):
    env = TwoExits()
    config = ISSConfig(**TWO_EXITS, grid_after=20)
    agent = ISSAgent(env.observation_space, env.action_space, config=config, seed=1)
    agent.train(env, 12)  # the record is saved half full
    agent.save(tmp_path / "model")
    loaded = ISSAgent.load(tmp_path / "model")
    assert not loaded.states_.built and loaded.states_.trials == 12
    straight, resumed = agent.train(env, 20), loaded.train(env, 20)
    assert straight.rows()[-1]["n_states"] == resumed.rows()[-1]["n_states"] and straight.success == resumed.success
    assert loaded.states_.cuts == agent.states_.cuts and np.array_equal(loaded.q_, agent.q_)
    agent.save(tmp_path / "built")
    again = ISSAgent.load(tmp_path / "built")
    assert again.states_.built and again.states_.cuts == agent.states_.cuts and np.array_equal(again.q_, agent.q_)


def test_iss_lost_sides_cuts_the_ball_s_and_the_goal_s_side_and_resumes_exactly(tmp_path):
    # On the soccer task the lost objects' positions are ball x and goal x (section 5): after the
    # build each is cut, at 0 where the returns did not cut it; a run saved after the build goes
    # on as it would have.
    env = gym.make(issrl.SOCCER_ENV_ID, start="paper")
    config = replace(ShootConfig(learner="iss-lost-sides", start="paper").agent_config(), grid_after=3)
    assert config.lost_position_features == (0, 2)
    agent = ISSAgent(env.observation_space, env.action_space, config=config, seed=0)
    agent.train(env, 4)
    cuts = agent.states_.cuts
    assert agent.states_.built and cuts[0] and cuts[2]
    plain = ISSAgent(env.observation_space, env.action_space, config=replace(config, grid_lost_sides=False), seed=0)
    plain.train(env, 4)
    assert all(cuts[k] == (plain.states_.cuts[k] or [0.0]) for k in (0, 2))
    assert [cuts[k] for k in (1, 3, 4)] == [plain.states_.cuts[k] for k in (1, 3, 4)]
    agent.save(tmp_path / "model")
    loaded = ISSAgent.load(tmp_path / "model")
    assert loaded.config.grid_lost_sides and loaded.states_.cuts == cuts
    assert agent.train(env, 2).success == loaded.train(env, 2).success and np.array_equal(agent.q_, loaded.q_)


def test_iss_action_cuts_builds_the_lost_sides_grid_less_the_cuts_the_action_does_not_need(tmp_path):
    env = gym.make(issrl.SOCCER_ENV_ID, start="paper")
    # Seed 2's first 10 trials support a cut on the ball's size that its steps' primitives do not
    # compare differently across: iss-lost-sides keeps it, iss-action-cuts drops it.
    config = replace(ShootConfig(learner="iss-action-cuts", start="paper").agent_config(), grid_after=10)
    assert config.grid_action_cuts and config.grid_lost_sides
    agent = ISSAgent(env.observation_space, env.action_space, config=config, seed=2)
    assert agent.train(env, 11).n_states[-1] == agent.states_.n_states and agent.states_.built
    sided = ISSAgent(env.observation_space, env.action_space, config=replace(config, grid_action_cuts=False), seed=2)
    sided.train(env, 11)  # the same trials up to the build: one cell, the same record
    kept = {(k, t) for k, c in enumerate(agent.states_.cuts) for t in c}
    assert kept < {(k, t) for k, c in enumerate(sided.states_.cuts) for t in c} and agent.states_.cuts[1] == []
    agent.save(tmp_path / "model")
    loaded = ISSAgent.load(tmp_path / "model")
    assert loaded.config.grid_action_cuts and loaded.states_.cuts == agent.states_.cuts
    assert agent.train(env, 2).success == loaded.train(env, 2).success and np.array_equal(agent.q_, loaded.q_)


def test_iss_sides_first_acts_over_the_ball_s_and_the_goal_s_side_from_the_first_trial(tmp_path):
    # In the real-robot condition, its 72 trials before the grid: four cells from the first trial,
    # the sign of ball x by that of goal x; a run saved before the build goes on as it would have.
    config = ShootConfig(learner="iss-sides-first", condition="real-robot", start="paper")
    env = gym.make(config.env_id, start="paper")
    agent = ISSAgent(env.observation_space, env.action_space, config=config.agent_config(), seed=0)
    assert agent.config.grid_sides_first and agent.config.grid_after == 100
    log = agent.train(env, 2)
    assert agent.states_.cuts == [[0.0], [], [0.0], [], []] and agent.n_states == 4 and not agent.states_.built
    assert log.n_states[-1] == agent.states_.size >= 2  # the cells visited
    assert agent.classify(np.array([-0.3, 0.1, 0.4, 0.2, 0.0])) == 1 and agent.classify(np.array([2.0, 0, -2.0, 0, 0])) == 2
    agent.save(tmp_path / "model")
    loaded = ISSAgent.load(tmp_path / "model")
    assert loaded.config.grid_sides_first and loaded.states_.cuts == agent.states_.cuts
    assert agent.train(env, 1).success == loaded.train(env, 1).success and np.array_equal(agent.q_, loaded.q_)


@pytest.mark.parametrize(
    "settings, message",
    [
        ({"grid_after": 0}, "grid_after=0"),
        ({"grid_after": 10}, "discount='per_step'"),
        ({**TWO_EXITS, "grid_after": 10, "action_mode": "paper"}, "action_mode='primitive'"),
        ({**TWO_EXITS, "grid_lost_sides": True, "lost_position_features": (0,)}, "needs grid_after"),
        ({**TWO_EXITS, "grid_after": 10, "grid_lost_sides": True}, r"lost_position_features=\(\)"),
        ({**TWO_EXITS, "grid_after": 10, "grid_lost_sides": 1}, "grid_lost_sides=1"),
        ({**TWO_EXITS, "grid_action_cuts": True}, "grid_action_cuts=True needs grid_after"),
        ({**TWO_EXITS, "grid_after": 10, "grid_action_cuts": "yes"}, "grid_action_cuts='yes'"),
        ({**TWO_EXITS, "grid_after": 10, "noise_aware": True}, "noise_aware=True widens"),
        ({**TWO_EXITS, "grid_after": 10, "grid_sides_first": True}, "grid_sides_first=True needs grid_lost_sides"),
        ({**TWO_EXITS, "grid_after": 10, "grid_lost_sides": True, "lost_position_features": (0,), "grid_sides_first": 1},
         "grid_sides_first=1"),
    ],
)
def test_bad_grid_settings_are_named(settings, message):
    with pytest.raises(ValueError, match=message):
        ISSConfig(**settings)

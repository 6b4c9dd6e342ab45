"""States from the returns (`issrl.learner.return_grid`): the record's returns by hand, the grid a
known case gives (the cuts the action needs, the lost objects' sides), the values afresh, resume,
a short run that learns, and the settings it refuses."""

import gymnasium as gym
import numpy as np
import pytest

import issrl
from issrl.experiments.config import ShootConfig
from issrl.learner import ISSAgent, ISSConfig, ReturnGridConfig, TimeRewards, ValuesConfig
from issrl.learner.return_grid import ReturnGrid
from issrl.learner.states import FinishedTrial
from issrl.segmentation.cut_support import RecordedSteps, step_returns, supported_cuts
from tests.tasks import TwoExits

REWARDS = TimeRewards(gamma=0.5, step_cost=0.1, goal=1.0, failure=-1.0)

TWO_EXITS = {"states": {"strategy": "return-grid", "after": 20},
             "values": {"rewards": {"scheme": "time", "gamma": 0.95, "goal": 0.0, "failure": -1.0, "step_cost": 0.1}}}
"""Costs per step and nothing at the goal: every return is negative, so an untried primitive's
`initial_q` of 0 is optimistic in every cell of the grid."""


def _end(grid: ReturnGrid, terminated: bool, success: bool) -> None:
    grid.end_trial(FinishedTrial([], [], terminated, success))


def _trial(grid: ReturnGrid, xs: list[float], primitive: int, terminated: bool, success: bool) -> None:
    for x in xs:
        grid.observe(primitive, np.array([x]), np.array([x]), 0)
    _end(grid, terminated, success)


def test_each_recorded_step_gets_its_return_to_the_trial_s_end_by_hand():
    grid = ReturnGrid(1, 2, after=5, rewards=REWARDS, max_cells=4)
    _trial(grid, [0.1, 0.2, 0.3], 0, terminated=True, success=True)
    # A goal: rewards -0.1, -0.1, -0.1 + 1; G2 = 0.9, G1 = -0.1 + 0.5 * 0.9, G0 = -0.1 + 0.5 * 0.35.
    _trial(grid, [0.4, 0.5], 1, terminated=True, success=False)
    # Out of play: G1 = -0.1 - 1, G0 = -0.1 + 0.5 * -1.1.
    _trial(grid, [0.6, 0.7], 0, terminated=False, success=False)
    # A time limit: endless acting, -0.1 / (1 - 0.5) = -0.2 past the end, so -0.2 at every step.
    saved, _ = grid.state_arrays()
    assert np.allclose(saved["grid_returns"], [0.075, 0.35, 0.9, -0.65, -1.1, -0.2, -0.2])
    assert saved["grid_trial_of"].tolist() == [0, 0, 0, 1, 1, 2, 2]
    assert saved["grid_primitives"].tolist() == [0, 0, 0, 1, 1, 0, 0]
    assert grid.trials == 3 and grid.resegment(end_of_trial=True) is None  # 3 of 5 trials recorded


def _two_sides(grid: ReturnGrid, trials: int, ys: tuple[float, ...] | None = None) -> np.ndarray | None:
    """Trials from x < 0 score with primitive 0, from x > 0 with primitive 1; the other goes out
    of play. y is noise, or a lost object's position drawn from `ys`. Returns the last count matrix."""
    rng = np.random.default_rng(0)
    t = None
    for k in range(trials):
        side, primitive = (-1.0 if k % 2 else 1.0), (k // 2) % 2
        ys_of = rng.uniform(-1.0, 1.0, size=5) if ys is None else rng.choice(ys, size=5)
        for x, y in zip(side * rng.uniform(0.1, 1.0, size=5), ys_of):
            s = np.array([x, y])
            grid.observe(primitive, s, s, grid.classify(s))
        _end(grid, terminated=True, success=(side < 0) == (primitive == 0))
        t = grid.resegment(end_of_trial=True)
        assert (t is None) == (k < trials - 1)
    return t


def test_the_grid_cuts_where_the_best_primitive_changes_and_inherits_nothing():
    # The returns differ across x = 0, and so does the primitive that scores: the grid is that cut.
    grid = ReturnGrid(2, 2, after=40, rewards=REWARDS, max_cells=4)
    t = _two_sides(grid, 40)
    assert not grid.cuts[1] and len(grid.cuts[0]) == 1 and -0.1 < grid.cuts[0][0] < 0.1
    assert t is not None and t.shape == (1, 2) and not t.any()  # the values start afresh (eq. 3)
    assert grid.built and grid.n_states == 2 and grid.size == 2
    assert grid.classify(np.array([-0.5, 0.0])) == 0 and grid.classify(np.array([0.5, 0.0])) == 1
    grid.observe(0, np.array([0.5, 0.0]), np.array([0.5, 0.0]), 1)
    assert len(grid.state_arrays()[0]["grid_points"]) == 0  # nothing is recorded once the grid is built


def test_the_lost_objects_sides_are_cut_at_0_where_the_returns_leave_them_uncut():
    # The case above, with feature 1 read as a lost object's position (+-L by its side): the
    # returns do not differ across its sign, so they leave it uncut and the sides cut it at 0.
    # Feature 0, which the returns cut, keeps their cut alone.
    plain, sided = (ReturnGrid(2, 2, after=40, rewards=REWARDS, max_cells=4, sides=sides) for sides in ((), (0, 1)))
    for grid in (plain, sided):
        _two_sides(grid, 40, ys=(-2.0, -0.3, 0.4, 2.0))
    assert plain.cuts[1] == [] and len(plain.cuts[0]) == 1
    assert sided.cuts == [plain.cuts[0], [0.0]] and sided.n_states == 4 and sided.size == 4
    assert sided.classify(np.array([-0.5, -2.0])) == 0 and sided.classify(np.array([-0.5, 0.4])) == 1
    assert sided.classify(np.array([0.5, -0.3])) == 2 and sided.classify(np.array([0.5, 2.0])) == 3
    with pytest.raises(ValueError, match=r"sides=\(2,\)"):
        ReturnGrid(2, 2, after=40, rewards=REWARDS, max_cells=4, sides=(2,))


def test_the_grid_drops_a_cut_across_which_the_return_only_shifts():
    # Left of x = 0 both primitives reach the goal, right of it primitive 1 does and 0 goes out of
    # play; above y = 0 every trial takes 6 more steps at 0.3 each, undiscounted (gamma 1), so the
    # return there is lower by the same amount whichever primitive. Each quadrant holds as many
    # trials of each primitive. The returns support both cuts; the action needs x alone.
    rewards = TimeRewards(gamma=1.0, step_cost=0.3, goal=1.0, failure=-1.0)
    grid = ReturnGrid(2, 2, after=120, rewards=rewards, max_cells=4)
    rng = np.random.default_rng(0)
    points, primitives, trial_of, ends, success = [], [], [], [], []
    for k in range(120):
        x, y = rng.uniform(0.05, 1.0, size=2) * [(-1) ** k, (-1) ** (k // 2)]
        primitive = (k // 4) % 2
        steps = 2 + 6 * (y > 0)
        for step in range(steps):
            grid.observe(primitive, np.array([x, y]), np.array([x, y]), 0)
            points.append([x, y])
            primitives.append(primitive)
            trial_of.append(k)
            ends.append(step == steps - 1)
            success.append(step == steps - 1 and (x < 0 or primitive == 1))
        _end(grid, terminated=True, success=x < 0 or primitive == 1)
        grid.resegment(end_of_trial=True)
    ends_ = np.array(ends)
    returns = step_returns(ends_, np.array(success), ends_, 1.0, 0.3, 1.0, -1.0)
    record = RecordedSteps(np.array(points), np.array(primitives), np.array(trial_of), returns)
    supported = supported_cuts(record, 2, 4, "fit", min_t=2.0, max_per_feature=2)
    assert sorted(cut.feature for cut in supported) == [0, 1]
    assert len(grid.cuts[0]) == 1 and grid.cuts[1] == [] and grid.n_states == 2 and abs(grid.cuts[0][0]) < 0.1


def test_a_short_run_learns_the_side_only_the_grid_can_tell():
    # One primitive everywhere scores only from the starts within 0.6 of its end: after 20 trials
    # in one cell the grid cuts the line, each cell tries both primitives afresh, and the learner
    # scores from nearly every start where one cell of the paper's segmentation does not (its
    # merge radius given, so that it stays one cell rather than refining its radius).
    one_cell = {"states": {"strategy": "segmentation", "split_by": ["reward"], "eps": 0.1}, "values": TWO_EXITS["values"]}
    for seed in range(3):
        env = TwoExits()
        grid = ISSAgent(env.observation_space, env.action_space, config=ISSConfig.from_dict(TWO_EXITS), seed=seed)
        one = ISSAgent(env.observation_space, env.action_space, config=ISSConfig.from_dict(one_cell), seed=seed)
        with_grid, without = grid.train(env, 80).success, one.train(env, 80).success
        assert isinstance(grid.states_, ReturnGrid) and grid.states_.built and grid.n_states >= 2
        assert np.mean(with_grid[-30:]) >= 0.85 > 0.75 >= np.mean(without[-30:])


def test_a_run_resumes_exactly_across_the_grid_s_build(tmp_path):
    env = TwoExits()
    agent = ISSAgent(env.observation_space, env.action_space, config=ISSConfig.from_dict(TWO_EXITS), seed=1)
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


def test_iss_action_cuts_cuts_the_ball_s_and_the_goal_s_side_and_resumes_exactly(tmp_path):
    # On the soccer task the lost objects' positions are ball x and goal x (section 5): after the
    # build each is cut (at 0 where the returns did not cut it); seed 2's first 10 trials support a
    # cut on the ball's size that the primitives do not compare differently across, which it
    # drops. A run saved after the build goes on as it would have.
    shoot = ShootConfig(learner="iss-action-cuts", start="paper", agent={"states": {"after": 10}})
    assert shoot.task_facts.lost_position_features == (0, 2)
    env = gym.make(issrl.SOCCER_ENV_ID, start="paper")
    agent = ISSAgent(env.observation_space, env.action_space, config=shoot.agent_config(), task=shoot.task_facts, seed=2)
    assert agent.train(env, 11).n_states[-1] == agent.states_.n_states and agent.states_.built
    cuts = agent.states_.cuts
    assert cuts[0] and cuts[2] and cuts[1] == []
    agent.save(tmp_path / "model")
    loaded = ISSAgent.load(tmp_path / "model")
    assert loaded.config == agent.config and loaded.task == agent.task and loaded.states_.cuts == cuts
    assert agent.train(env, 2).success == loaded.train(env, 2).success and np.array_equal(agent.q_, loaded.q_)


@pytest.mark.parametrize(
    "settings, message",
    [
        ({"states": {"strategy": "return-grid", "after": 0}}, "states.after=0"),
        ({"states": {"strategy": "return-grid"}}, "values.rewards.scheme='time'"),
        ({**TWO_EXITS, "actions": {"mode": "paper"}}, "actions.mode='paper'.*'return-grid'"),
        ({"states": {"strategy": "return-grid", "sides": [0]}}, r"unknown setting\(s\) \['states.sides'\]"),
        ({"states": {"strategy": "grid"}}, "states.strategy='grid'"),
    ],
)
def test_bad_grid_settings_are_named(settings, message):
    with pytest.raises(ValueError, match=message):
        ISSConfig.from_dict(settings)


def test_the_grid_needs_rewards_per_control_step_as_a_type():
    with pytest.raises(ValueError, match="scheme='time', not 'env'"):
        ISSConfig(states=ReturnGridConfig(), values=ValuesConfig())
    assert ISSConfig(states=ReturnGridConfig(), values=ValuesConfig(rewards=TimeRewards())).states.after == 300

"""Values planned from recorded control steps: re-cutting, value iteration, the memory, resume."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from issrl.agent import ISSAgent, ISSConfig
from issrl.baselines import UniformGrid
from issrl.learner import FixedStates
from issrl.learner.planning import MacroActions, Rewards, TrajectoryMemory, plan_values, recut
from tests.tasks import PointRobot2D

REWARDS = Rewards(goal=1.0, failure=-1.0, action=-0.1)


def _flags(n, first=(), terminated=(), success=(), done=()):
    def mask(where):
        m = np.zeros(n, dtype=bool)
        m[list(where)] = True
        return m
    return mask(first), mask(terminated), mask(success), mask(done)


class Line:
    """A partition of a 1-D sensor at given thresholds."""

    def __init__(self, *cuts):
        self.cuts = np.array(cuts)

    @property
    def n_states(self):
        return len(self.cuts) + 1

    def state(self, observation):
        return int(np.searchsorted(self.cuts, observation[0], side="right"))


def test_one_trajectory_recut_under_two_partitions_by_hand():
    # One trial of six steps along a line, primitive 0 then 1 then 0: s = 0.1 ... 0.6, ending in the goal.
    s = np.array([[0.1], [0.2], [0.3], [0.4], [0.5], [0.6]])
    s_next = np.array([[0.2], [0.3], [0.4], [0.5], [0.6], [0.7]])
    primitive = np.array([0, 0, 0, 1, 0, 0])
    first, terminated, success, done = _flags(6, first=[0], terminated=[5], success=[5], done=[5])
    coarse, fine = FixedStates(Line(0.45)), FixedStates(Line(0.25, 0.45, 0.65))
    cut = recut(coarse.classify_many(s), coarse.classify_many(s_next), primitive, first, terminated, success, done,
                REWARDS, max_steps=60)
    # Coarse: state 0 = [0, 0.45), 1 = [0.45, 1). Runs: (0, prim 0, 3 steps, ends in 0: primitive changes),
    # (0, prim 1, 1 step, 0.4 -> 0.5 into state 1), (1, prim 0, 2 steps, goal).
    assert cut.state.tolist() == [0, 0, 1] and cut.primitive.tolist() == [0, 1, 0]
    assert cut.steps.tolist() == [3, 1, 2] and cut.next_state.tolist() == [0, 1, 1]
    assert cut.reward.tolist() == [-0.1, -0.1, 1.0] and cut.terminal.tolist() == [False, False, True]
    cut = recut(fine.classify_many(s), fine.classify_many(s_next), primitive, first, terminated, success, done,
                REWARDS, max_steps=60)
    # Fine: 0 = [0, .25), 1 = [.25, .45), 2 = [.45, .65), 3 = [.65, 1). Runs: (0, prim 0, 0.1 -> 0.3, 2 steps),
    # (1, prim 0, 1 step, ends in 1: primitive changes), (1, prim 1, 0.4 -> 0.5), (2, prim 0, 0.5 -> 0.7, goal).
    assert cut.state.tolist() == [0, 1, 1, 2] and cut.primitive.tolist() == [0, 0, 1, 0]
    assert cut.steps.tolist() == [2, 1, 1, 2] and cut.next_state.tolist() == [1, 1, 2, 3]
    assert cut.reward.tolist() == [-0.1, -0.1, -0.1, 1.0]


def test_recut_applies_the_step_cap_trial_starts_and_failures():
    # Seven steps in one state with one primitive, cap 3, a new trial at step 5 that fails at step 6.
    state = np.zeros(7, dtype=np.int64)
    first, terminated, success, done = _flags(7, first=[0, 5], terminated=[6], done=[6])
    cut = recut(state, state, np.zeros(7, dtype=np.int64), first, terminated, success, done, REWARDS, max_steps=3)
    assert cut.steps.tolist() == [3, 2, 2] and cut.reward.tolist() == [-0.1, -0.1, -1.0]
    assert cut.terminal.tolist() == [False, False, True]


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 2), st.integers(0, 1), st.booleans()), min_size=1, max_size=40),
       st.integers(1, 5))
def test_recut_covers_every_step_once(steps, cap):
    state = np.array([x for x, _, _ in steps])
    next_state = np.concatenate([state[1:], [0]])
    primitive = np.array([m for _, m, _ in steps])
    first = np.array([f for _, _, f in steps])
    zeros = np.zeros(len(steps), dtype=bool)
    cut = recut(state, next_state, primitive, first, zeros, zeros, zeros, REWARDS, max_steps=cap)
    assert cut.steps.sum() == len(steps) and cut.steps.max() <= cap
    begins = np.concatenate([[0], np.cumsum(cut.steps)[:-1]])
    assert np.array_equal(state[begins], cut.state) and np.array_equal(primitive[begins], cut.primitive)


def test_value_iteration_on_a_three_state_semi_mdp_by_hand():
    # State 0 --m0, 2 steps--> 1 --m0, 1 step--> goal (+1). From 0, m1 reaches the goal after 5 steps,
    # seen twice: once +1, once a failure -1 (mean 0). State 2 --m0--> 0 (3 steps). Per-step gamma 0.9.
    macros = MacroActions(
        state=np.array([0, 1, 0, 0, 2]), primitive=np.array([0, 0, 1, 1, 0]),
        reward=np.array([-0.1, 1.0, 1.0, -1.0, -0.1]), steps=np.array([2, 1, 5, 5, 3]),
        next_state=np.array([1, 1, 0, 0, 0]), terminal=np.array([False, True, True, True, False]),
    )
    q0 = np.full((3, 2), -5.0)  # never-recorded pairs keep this
    q, planned = plan_values(macros, q0, 2, discount=0.9 ** macros.steps, tolerance=1e-12)
    # Q(1, m0) = 1; Q(0, m0) = -0.1 + 0.81 * 1 = 0.71; Q(0, m1) = (1 - 1) / 2 = 0; Q(2, m0) = -0.1 + 0.729 * 0.71.
    assert q[1, 0] == pytest.approx(1.0) and q[0, 0] == pytest.approx(0.71) and q[0, 1] == pytest.approx(0.0)
    assert q[2, 0] == pytest.approx(-0.1 + 0.729 * 0.71)
    assert planned.tolist() == [[True, True], [True, False], [True, False]]
    assert q[1, 1] == -5.0 and q[2, 1] == -5.0


def test_value_iteration_reaches_the_fixed_point_of_a_self_loop():
    # One state whose only action stays in it (cost -0.1, gamma 0.5) half the time and scores +1 otherwise:
    # Q = 0.5 (-0.1 + 0.5 Q) + 0.5 * 1, so Q = 0.45 / 0.75 = 0.6.
    macros = MacroActions(np.array([0, 0]), np.array([0, 0]), np.array([-0.1, 1.0]), np.array([1, 1]),
                          np.array([0, 0]), np.array([False, True]))
    q, _ = plan_values(macros, np.zeros((1, 1)), 1, discount=np.full(2, 0.5), tolerance=1e-12)
    assert q[0, 0] == pytest.approx(0.6)


def test_the_memory_keeps_the_newest_steps_and_round_trips():
    memory = TrajectoryMemory(capacity=4, dim=2)
    for k in range(6):
        memory.record(np.full(2, k), k % 3, np.full(2, k + 1), k, k + 1, first=k == 0, terminated=k == 5,
                      success=False, done=k == 5)
    assert len(memory) == 4 and memory.ordered("primitive").tolist() == [2, 0, 1, 2]
    memory.invalidate()
    copy = TrajectoryMemory.from_arrays(memory.arrays(), 4, 2)
    for name in ("s", "s_next", "primitive", "state", "done", "first"):
        assert np.array_equal(copy.ordered(name), memory.ordered(name))
    assert copy.stale
    with pytest.raises(ValueError, match="more than its capacity 3"):
        TrajectoryMemory.from_arrays(memory.arrays(), 3, 2)


# Policy A splits (as the defaults did when this was written): 30 trials then overflow the memory.
PLANNING = {"variance_threshold": 1e-5, "eps": 0.04, "action_mode": "primitive", "plan_memory": 2000,
            "split_by": ("prediction", "reward", "value")}


def test_planning_is_resumed_exactly_after_a_save(tmp_path):
    env = PointRobot2D()
    agent = ISSAgent(env.observation_space, env.action_space, config=ISSConfig(**PLANNING), seed=3)
    agent.train(env, 30)
    assert len(agent.trajectories_) == 2000 and agent.trajectories_.recorded > 2000
    agent.save(tmp_path / "model")
    loaded = ISSAgent.load(tmp_path / "model")
    straight = [{k: v for k, v in row.items() if k != "wall_time_s"} for row in agent.train(env, 10).rows()]
    resumed = [{k: v for k, v in row.items() if k != "wall_time_s"} for row in loaded.train(env, 10).rows()]
    assert resumed == straight and np.array_equal(loaded.q_, agent.q_)


def test_planning_learns_the_point_task_where_one_update_per_action_has_not_yet():
    # The same grid, macro actions and rewards; only planning from the recorded steps differs. With the
    # step cap at 60, a "stay" or a wall-bound action eats most of a trial: one update per action
    # has scored almost nothing after 60 trials (0-5 % over the last 20, measured), planning 65-95 %.
    def success(plan_memory, seed):
        env = PointRobot2D()
        config = ISSConfig(action_mode="primitive", plan_memory=plan_memory)
        grid = FixedStates(UniformGrid(low=(0.0, 0.0), high=(1.0, 1.0), bins=5))
        agent = ISSAgent(env.observation_space, env.action_space, config=config, seed=seed, states=grid)
        return np.mean(agent.train(env, 60).success[-20:])

    planned = [success(5000, seed) for seed in range(4)]
    unplanned = [success(0, seed) for seed in range(4)]
    assert np.mean(planned) >= 0.7 and min(planned) >= 0.5
    assert np.mean(unplanned) <= 0.2


def test_planning_needs_the_primitive_action_mode():
    with pytest.raises(ValueError, match="plan_memory=10 needs action_mode='primitive'"):
        ISSConfig(plan_memory=10, action_mode="paper")

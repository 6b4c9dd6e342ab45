"""The learner (sections 2-4): equations by hand, contract, persistence, bad input, learning."""

import json

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

from issrl.experiments.compare_report import trials_to_success
from issrl.learner import (
    LEARNERS, ActionsConfig, FixedGridConfig, ISSAgent, ISSConfig, MacroTransition, PaperRewards, Persist,
    ReturnGridConfig, TaskFacts, TimeRewards, ValuesConfig, eq2_primitive, named_learner, q_learning_update,
)
from issrl.learner.config import merged
from issrl.learner.norm import Norm
from issrl.learner.rewards import action_returns
from issrl.baselines import UniformGrid
from issrl.learner.states import FinishedTrial, FixedStates
from issrl.learner.values import replay
from issrl.segmentation.transfer import count_matrix
from tests.tasks import Corridor, Flicker, PointRobot2D

POINT = {"states": {"split_by": ["prediction", "reward"], "eps": 0.04, "variance_threshold": 1e-5},
         "values": {"replay_backward": False, "rewards": {"scheme": "paper"}}, "actions": {"mode": "paper", "epsilon": 0.1}}
"""The paper's method (target states, policies A and B, one update per action, 10 % random
actions) at the point task's scale."""


def point_config(**parts) -> ISSConfig:
    """`POINT` with the nested `parts` put in."""
    return ISSConfig.from_dict(merged(POINT, parts))


def _rows(log) -> list[dict]:
    """A training log's rows without their wall times (which no two runs share)."""
    return [{k: v for k, v in row.items() if k != "wall_time_s"} for row in log.rows()]


def trained(trials=20, seed=0, **parts) -> tuple[ISSAgent, PointRobot2D]:
    env = PointRobot2D()
    agent = ISSAgent(env.observation_space, env.action_space, config=point_config(**parts), seed=seed)
    agent.train(env, trials)
    return agent, env


# ---------------------------------------------------------------- equations by hand
def test_eq1_on_a_two_state_chain_by_hand():
    # s0 --a--> s1 --a--> goal, r = -0.1 then +1; alpha 0.5, gamma 0.9, Q starts at 0.
    q0 = q1 = 0.0
    for _ in range(2):
        q0 = q_learning_update(q0, -0.1, q1, alpha=0.5, gamma=0.9, terminal=False)
        q1 = q_learning_update(q1, 1.0, 0.0, alpha=0.5, gamma=0.9, terminal=True)
    # Pass 1: q0 = 0.5 * (-0.1 + 0) = -0.05, q1 = 0.5. Pass 2: q0 = 0.5 * -0.05 + 0.5 * (-0.1 + 0.45) = 0.15, q1 = 0.75.
    assert q0 == pytest.approx(0.15) and q1 == pytest.approx(0.75)


def test_eq1_bootstraps_unless_terminal():
    assert q_learning_update(1.0, 0.0, 10.0, alpha=1.0, gamma=0.5, terminal=False) == 5.0
    assert q_learning_update(1.0, 0.0, 10.0, alpha=1.0, gamma=0.5, terminal=True) == 0.0


def test_eq2_chooses_the_primitive_whose_predicted_gradient_points_to_the_target():
    primitives = np.array([0, 1, 2])
    coef = np.zeros((3, 2, 2))
    intercept = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]])  # +x, +y, -x
    s = np.array([0.5, 0.5])
    weights = np.ones(2)
    assert eq2_primitive(np.array([0.5, 2.5]), s, primitives, coef, intercept, weights) == 1
    assert eq2_primitive(np.array([-1.0, 0.6]), s, primitives, coef, intercept, weights) == 2
    # A state-dependent model: A s + b for primitive 0 at s is (0.5, 0.5) + (1, 0).
    coef[0] = np.eye(2)
    assert eq2_primitive(np.array([2.0, 1.0]), s, primitives, coef, intercept, weights) == 0


def test_eq2_respects_the_weighted_norm():
    primitives = np.array([4, 7])
    coef = np.zeros((2, 2, 2))
    intercept = np.array([[1.0, 0.0], [0.0, 0.3]])
    target, s = np.array([1.0, 1.0]), np.zeros(2)
    assert eq2_primitive(target, s, primitives, coef, intercept, np.array([1.0, 1.0])) == 4
    assert eq2_primitive(target, s, primitives, coef, intercept, np.array([0.1, 10.0])) == 7


# ---------------------------------------------------------------- contract
def test_queries_before_training_are_clear_errors():
    env = PointRobot2D()
    agent = ISSAgent(env.observation_space, env.action_space)
    with pytest.raises(RuntimeError, match="not been trained"):
        agent.classify(np.zeros(2))
    with pytest.raises(RuntimeError, match="not been trained"):
        _ = agent.n_states


def test_hyperparameters_are_stored_as_given():
    env = PointRobot2D()
    config, task = ISSConfig(values=ValuesConfig(alpha=0.5)), TaskFacts(dt_s=0.5)
    agent = ISSAgent(env.observation_space, env.action_space, config=config, task=task, seed=3)
    assert agent.seed == 3 and agent.config is config and agent.task is task
    assert not hasattr(agent, "values_")
    assert ISSAgent(env.observation_space, env.action_space).config == ISSConfig() == named_learner("iss")


def test_same_seed_same_log_and_q_table():
    logs = []
    for _ in range(2):
        env = PointRobot2D()
        agent = ISSAgent(env.observation_space, env.action_space, config=point_config(), seed=4)
        logs.append(_rows(agent.train(env, 30)))
    assert logs[0] == logs[1]
    a, _ = trained(trials=30, seed=4)
    b, _ = trained(trials=30, seed=4)
    assert a.q_.shape == b.q_.shape and np.array_equal(a.q_, b.q_)
    assert np.array_equal(a.states_.store.s[: a.n_data], b.states_.store.s[: b.n_data])
    c, _ = trained(trials=30, seed=5)
    assert not (c.q_.shape == a.q_.shape and np.array_equal(c.q_, a.q_))


def test_training_log_has_one_row_per_trial():
    env = PointRobot2D()
    agent = ISSAgent(env.observation_space, env.action_space, config=point_config())
    log = agent.train(env, 7)
    assert len(log) == 7 and log.trial == list(range(7))
    row = log.rows()[0]
    assert set(row) == {"trial", "success", "steps", "env_return", "n_states", "n_data", "wall_time_s"}
    assert agent.train(env, 2).trial == [7, 8], "training continues where it stopped"


def test_callback_sees_every_trial_and_can_stop_training():
    env = PointRobot2D()
    agent = ISSAgent(env.observation_space, env.action_space, config=point_config())
    seen = []
    log = agent.train(env, 10, callback=lambda trial, row: seen.append(trial) or trial < 3)
    assert seen == [0, 1, 2, 3] and len(log) == 4


def test_split_states_inherit_their_parents_q():
    agent, _ = trained(trials=10)
    seg = agent.states_.segmentation
    parent = int(np.argmax(np.bincount(seg.labels[: agent.n_data])))
    agent.q_[parent, :5] = [0.1, 0.2, 0.3, 0.4, 0.5]
    old_labels, n_old = seg.labels[: agent.n_data].copy(), seg.n_states
    members = seg.members(parent)
    child = seg._apply_split(parent, members[: len(members) // 2])
    agent.values_.transfer(count_matrix(old_labels, seg.labels[: agent.n_data], n_old, seg.n_states))
    assert agent.q_[child, :5] == pytest.approx([0.1, 0.2, 0.3, 0.4, 0.5])
    assert agent.q_[parent, :5] == pytest.approx([0.1, 0.2, 0.3, 0.4, 0.5])


def test_steps_across_a_visibility_change_never_enter_the_models():
    task = TaskFacts(lost_position_features=(0,), lost_position_threshold=1.5)
    for lost, stored in ((True, False), (False, True)):
        env = Flicker(lost=lost)
        agent = ISSAgent(env.observation_space, env.action_space, task=task)
        agent.train(env, 2)
        assert (agent.n_data > 0) == stored


def test_act_follows_the_learned_policy():
    agent, env = trained(trials=20)
    obs, _ = env.reset(seed=123)
    agent.reset_policy()
    action = agent.act(obs)
    assert env.action_space.contains(action)


def _replayed(rewards) -> np.ndarray:
    """Two macro actions in one state of the point task, the second reaching the goal, replayed
    last to first through the agent's eq. 1 (alpha 0.25): the Q of primitives 0 and 1."""
    env = PointRobot2D()
    agent = ISSAgent(env.observation_space, env.action_space,
                     config=ISSConfig(values=ValuesConfig(alpha=0.25, rewards=rewards)))
    agent.train(env, 0)
    a, b, c = np.array([0.1, 0.1]), np.array([0.15, 0.1]), np.array([0.9, 0.9])
    trial = [MacroTransition(a, 0, None, -0.1, b, False, 5), MacroTransition(b, 1, None, 1.0, c, True, 7)]
    replay(trial[::-1], agent.states_, agent.values_, agent._q_update)
    return agent.q_[0, :2]


def test_backward_replay_carries_the_goal_back_along_the_trial_by_hand():
    # Replayed last to first: Q(0, 1) = 0.25 * 1 = 0.25, then Q(0, 0) = 0.25 * (-0.1 + 0.9 * 0.25)
    # = 0.03125. Replayed first to last, Q(0, 0) would be 0.25 * -0.1 = -0.025.
    assert _replayed(PaperRewards(gamma=0.9)) == pytest.approx([0.03125, 0.25])


def test_per_step_discount_raises_gamma_to_the_action_duration_by_hand():
    # The same two actions, gamma per control step: Q(0, 1) = 0.25, then Q(0, 0) = 0.25 *
    # (-0.1 + 0.9**5 * 0.25) = 0.25 * (-0.1 + 0.1476225) = 0.011905625.
    assert _replayed(TimeRewards(gamma=0.9)) == pytest.approx([0.011905625, 0.25])


def test_a_run_with_binding_motion_cuts_resumes_exactly(tmp_path):
    # The defaults on MountainCar cut the velocity's sign by motion in the first trial; the cut
    # sides are saved with the model, so the loaded agent classifies new places as the saved one.
    env = gym.make("MountainCar-v0")
    agent = ISSAgent(env.observation_space, env.action_space, seed=3)
    agent.train(env, 5)
    sides = [agent.states_.segmentation.cut_sides(k) for k in range(agent.n_states)]
    assert any(sides)
    agent.save(tmp_path / "model")
    loaded = ISSAgent.load(tmp_path / "model")
    assert [loaded.states_.segmentation.cut_sides(k) for k in range(loaded.n_states)] == sides
    straight = _rows(agent.train(env, 5))
    resumed = _rows(loaded.train(env, 5))
    assert resumed == straight and np.array_equal(loaded.q_, agent.q_)


def test_the_default_balances_the_pole_by_a_tie_cut_and_resumes_exactly(tmp_path):
    # CartPole pays +1 a step, so the tie split acts: on seed 0 the first tie cut comes after 65
    # episodes, once exploration has made up each primitive's visits for its test, and the pole
    # stays up for all 500 steps of each of episodes 77-96 (F53, F61).
    env = gym.make("CartPole-v1")
    agent = ISSAgent(env.observation_space, env.action_space, seed=0)
    first = agent.train(env, 66)
    assert max(first.steps[:20]) < 30 and agent.states_.splits["T"] >= 1
    assert len(agent.states_.segmentation.tie_directions()) == agent.states_.splits["T"]
    assert agent.values_.optimism == pytest.approx(100.0)  # +1 over 1 - 0.99
    agent.save(tmp_path / "model")
    loaded = ISSAgent.load(tmp_path / "model")
    straight = _rows(agent.train(env, 30))
    resumed = _rows(loaded.train(env, 30))
    assert resumed == straight and np.array_equal(loaded.q_, agent.q_)
    assert [row["steps"] for row in straight[-20:]] == [500] * 20


def test_a_run_saved_while_its_first_tie_is_in_sight_resumes_exactly(tmp_path):
    # On seed 0 the one state's record shows a tie after 30 episodes, short of the test's visits:
    # exploration is making them up (F61), and a resumed run goes on doing so.
    env = gym.make("CartPole-v1")
    agent = ISSAgent(env.observation_space, env.action_space, seed=0)
    agent.train(env, 30)
    assert agent.n_states == 1 and agent.states_.tie_in_sight
    agent.save(tmp_path / "model")
    loaded = ISSAgent.load(tmp_path / "model")
    assert loaded.states_.tie_in_sight
    straight = _rows(agent.train(env, 20))
    resumed = _rows(loaded.train(env, 20))
    assert resumed == straight and np.array_equal(loaded.q_, agent.q_)


def test_replay_changes_learning_only_when_asked():
    plain, _ = trained(trials=15)
    replayed, _ = trained(trials=15, values={"replay_backward": True})
    assert not (plain.q_.shape == replayed.q_.shape and np.allclose(plain.q_, replayed.q_))


# ---------------------------------------------------------------- persistence
def test_save_and_load_give_back_exactly_what_was_saved(tmp_path):
    agent, env = trained(trials=25)
    agent.save(tmp_path / "model")
    loaded = ISSAgent.load(tmp_path / "model")
    assert loaded.config == agent.config and loaded.task == agent.task and loaded.trials_done_ == agent.trials_done_
    assert np.array_equal(loaded.q_, agent.q_) and np.array_equal(loaded.targets_, agent.targets_)
    assert np.array_equal(loaded.states_.data()[1], agent.states_.data()[1])
    for probe in np.random.default_rng(0).uniform(0, 1, size=(20, 2)):
        assert loaded.classify(probe) == agent.classify(probe)
    # Training on from the loaded copy is training on from the original.
    assert loaded.train(env, 10).rows()[0]["n_data"] == agent.train(env, 10).rows()[0]["n_data"]
    assert np.array_equal(loaded.q_, agent.q_)


def test_saved_model_is_plain_json_and_pickle_free_npz(tmp_path):
    agent, _ = trained(trials=5)
    agent.save(tmp_path)
    document = json.loads((tmp_path / "agent.json").read_text())
    assert document["format"] == "issrl.ISSAgent/3"
    assert ISSConfig.from_dict(document["config"]) == agent.config
    with np.load(tmp_path / "agent.npz", allow_pickle=False) as archive:
        assert "q" in archive.files


@pytest.mark.parametrize(
    "damage, message",
    [
        (lambda p: (p / "agent.json").write_text("{not json"), "not a valid JSON"),
        (lambda p: (p / "agent.json").write_text('{"format": "sklearn"}'), "not an issrl ISSAgent"),
        (lambda p: (p / "agent.npz").write_bytes(b"garbage"), "not a valid .npz"),
        (lambda p: (p / "agent.npz").unlink(), "does not exist"),
    ],
)
def test_corrupt_or_foreign_model_files_are_refused(tmp_path, damage, message):
    agent, _ = trained(trials=5)
    agent.save(tmp_path)
    damage(tmp_path)
    with pytest.raises((ValueError, FileNotFoundError), match=message):
        ISSAgent.load(tmp_path)


def test_inconsistent_arrays_are_refused(tmp_path):
    agent, _ = trained(trials=5)
    agent.save(tmp_path)
    with np.load(tmp_path / "agent.npz") as archive:
        arrays = dict(archive)
    arrays["q"] = arrays["q"][:, :-1]
    np.savez(tmp_path / "agent.npz", **arrays)
    with pytest.raises(ValueError, match="'q'"):
        ISSAgent.load(tmp_path)


# ---------------------------------------------------------------- bad input
def test_spaces_must_be_box_and_discrete():
    with pytest.raises(TypeError, match="Box"):
        ISSAgent(spaces.Discrete(3), spaces.Discrete(2))
    with pytest.raises(TypeError, match="Discrete"):
        ISSAgent(spaces.Box(0, 1, (2,)), spaces.Box(0, 1, (1,)))


def test_unknown_hyperparameter_is_named():
    with pytest.raises(ValueError, match=r"\['learning_rate'\]"):
        ISSConfig.from_dict({"learning_rate": 0.1})
    with pytest.raises(ValueError, match=r"\['values.learning_rate'\].*values.alpha"):
        ISSConfig.from_dict({"values": {"learning_rate": 0.1}})
    with pytest.raises(TypeError, match="ISSConfig"):
        ISSAgent(spaces.Box(0, 1, (2,)), spaces.Discrete(2), config={"alpha": 0.1})
    with pytest.raises(TypeError, match="TaskFacts"):
        ISSAgent(spaces.Box(0, 1, (2,)), spaces.Discrete(2), task={"dt_s": 0.1})


@pytest.mark.parametrize(
    "settings, message",
    [
        ({"values": {"alpha": 1.5}}, "values.alpha=1.5"),
        ({"states": {"beta": 1.0}}, "states.beta=1.0"),
        ({"actions": {"mode": "macro"}}, "actions.mode='macro'"),
        ({"states": {"eps": float("nan")}}, "states.eps=nan"),
        ({"states": {"min_region_data": 0}}, "states.min_region_data=0"),
        ({"states": {"split_by": ["reward", "action"]}}, "split_by="),
        ({"values": {"rewards": {"scheme": "per_second"}}}, "values.rewards.scheme='per_second'"),
        ({"values": {"rewards": {"gamma": "abc"}}}, "values.rewards.gamma='abc' is not a number"),
        ({"values": {"rewards": {"scheme": "time", "step_cost": -0.1}}}, "values.rewards.step_cost=-0.1"),
        ({"values": {"rewards": {"scheme": "time", "action": -0.1}}}, r"\['values.rewards.action'\]"),
        ({"actions": {"persist": {"margin": float("nan")}}}, "actions.persist.margin=nan"),
        ({"actions": {"persist": {"margin": "0.1"}}}, "actions.persist.margin='0.1'"),
        ({"states": {"strategy": "return-grid", "eps": 0.1}}, r"\['states.eps'\]"),
    ],
)
def test_bad_hyperparameter_values_are_named(settings, message):
    with pytest.raises(ValueError, match=message):
        ISSConfig.from_dict(settings)


@pytest.mark.parametrize(
    "facts, message",
    [
        ({"feature_weights": (1.0, -1.0)}, "feature_weights"),
        ({"feature_weights": (1.0,)}, "feature_weights has 1"),
        ({"lost_position_features": (5,)}, "entry 5"),
        ({"dt_s": 0.0}, "dt_s=0.0"),
        ({"gradient_window": 0}, "gradient_window=0"),
        ({"success_when": "sometimes"}, "success_when='sometimes'"),
    ],
)
def test_bad_task_facts_are_named(facts, message):
    with pytest.raises(ValueError, match=message):
        ISSAgent(spaces.Box(0, 1, (2,)), spaces.Discrete(2), task=TaskFacts(**facts))


def test_nan_and_wrongly_shaped_observations_are_refused():
    agent, _ = trained(trials=2)
    for bad in ([np.nan, 0.5], [np.inf, -np.inf], [0.5, -np.inf]):
        with pytest.raises(ValueError, match="NaN"):
            agent.classify(np.array(bad))
    # Huge but finite entries whose sum overflows are still observations.
    agent.classify(np.array([1e308, 1e308]))
    with pytest.raises(ValueError, match=r"shape \(3,\)"):
        agent.classify(np.zeros(3))


def test_an_environment_with_other_spaces_is_refused():
    agent = ISSAgent(spaces.Box(0, 1, (3,)), spaces.Discrete(5))
    with pytest.raises(ValueError, match="differ"):
        agent.train(PointRobot2D(), 1)


@pytest.mark.parametrize("name", LEARNERS)
def test_every_named_learner_round_trips_through_plain_data(name):
    config = named_learner(name)
    assert ISSConfig.from_dict(json.loads(json.dumps(config.to_dict()))) == config
    facts = TaskFacts(feature_weights=(1.0, 2.0), lost_position_features=(0,))
    assert TaskFacts.from_dict(json.loads(json.dumps(facts.to_dict()))) == facts


def test_a_named_learner_takes_settings_over_its_own():
    config = named_learner("iss-persist-time", {"states": {"eps": 0.2}, "actions": {"persist": {"margin": 0.3}}})
    assert config.states.eps == 0.2 and config.states.split_by == ("reward",)
    assert config.actions.persist == Persist(margin=0.3, moved=0.1)
    grid = named_learner("iss-action-cuts", {"states": {"after": 50}})
    assert grid.states == ReturnGridConfig(after=50)
    with pytest.raises(ValueError, match="'iss-magic' is not one of"):
        named_learner("iss-magic")


# ---------------------------------------------------------------- learning
@pytest.mark.slow
def test_learns_the_point_task_with_far_fewer_states_than_a_grid():
    # Random play scores a few per cent; the 0.05 resolution grid of the unit square has 400 cells.
    env = PointRobot2D()
    agent = ISSAgent(env.observation_space, env.action_space, config=point_config())
    log = agent.train(env, 300)
    success = np.array(log.success, dtype=float)
    assert success[:20].mean() <= 0.2
    assert success[-50:].mean() >= 0.8
    assert agent.n_states <= 40


@pytest.mark.slow
def test_mountain_car_reaches_the_goal_and_episodes_shorten():
    env = gym.make("MountainCar-v0")
    # Thresholds by hand, with the split policies this was written for (policy A beside B and the
    # value split). With the motion split added too these thresholds do not shorten the episodes
    # within 150 (176 steps over episodes 51-150 against 159 over the first 50); the defaults'
    # data-scaled thresholds do (`test_mountain_car_is_learned_with_no_settings`).
    config = ISSConfig.from_dict({"states": {"variance_threshold": 1e-6, "eps": 0.02,
                                             "split_by": ["prediction", "reward", "value"]}})
    agent = ISSAgent(env.observation_space, env.action_space, config=config)
    log = agent.train(env, 150)
    steps = np.array(log.steps)
    assert any(log.success)
    assert steps[50:150].mean() < steps[:50].mean() - 10


def test_the_model_data_rule_has_one_owner_by_hand():
    # 2 (dim + 1) by default; never below dim + 2, where the unbiased residual variance exists.
    from issrl.learner import SegmentationConfig

    assert SegmentationConfig().model_data(5) == 12
    assert SegmentationConfig(min_model_data=3).model_data(5) == 7
    assert SegmentationConfig(min_model_data=20).model_data(5) == 20


def test_each_action_s_return_to_the_trial_s_end_by_hand():
    # Two actions: -0.1 over 5 steps, then +1 over 7 steps; per-step gamma 0.9:
    # G_2 = 1, G_1 = -0.1 + 0.9**5 * 1 = 0.49049.
    assert action_returns([-0.1, 1.0], [0.9**5, 0.9**7], terminated=True) == pytest.approx([-0.1 + 0.9**5, 1.0])


def test_a_trial_cut_by_the_time_limit_goes_on_as_endless_acting_by_hand():
    # Two actions, the last cut by the time limit (not terminal): -0.1 over 1 step, -0.3 over 3;
    # per-step gamma 0.9, so the discounts are 0.9 and 0.729, their mean 0.8145, and the mean
    # reward -0.2. The tail after the cut is -0.2 / (1 - 0.8145) = -1.0781671...;
    # G_2 = -0.3 + 0.729 * tail = -1.0859838..., G_1 = -0.1 + 0.9 * G_2 = -1.0773854...
    # (with the tail at 0, G_2 would be -0.3, above every other return of the trial).
    found = action_returns([-0.1, -0.3], [0.9, 0.729], terminated=False)
    assert found == pytest.approx([-1.0773854, -1.0859838], abs=1e-6)


def test_the_cut_trial_s_tail_is_endless_failure_at_the_defaults_by_hand():
    # Per action, gamma 0.9, every action -0.1: the tail is -0.1 / 0.1 = -1, so every return of
    # the cut trial is -0.1 + 0.9 * -1 = -1, wherever in the trial it was recorded.
    assert action_returns([-0.1] * 3, [0.9] * 3, terminated=False) == pytest.approx([-1.0, -1.0, -1.0])
    assert action_returns([], [], terminated=False) == []


def test_the_value_split_s_data_get_their_action_s_return():
    # One fresh datum per action (at x = 3, 6 on the point task, after one trial): each gets the
    # return of its action once; the other split policies record none.
    for split_by, recorded in ((["value"], True), (["reward"], False)):
        env = PointRobot2D()
        agent = ISSAgent(env.observation_space, env.action_space,
                         config=ISSConfig.from_dict({"states": {"split_by": split_by}}))
        agent.train(env, 1)
        store = agent.states_.store
        data = [store.observe(0, np.array([3.0 * (k + 1), 5.0]), np.zeros(2))[0] for k in range(2)]
        sums, counts = store.return_sum[data].copy(), store.return_count[data].copy()
        agent.states_.end_trial(FinishedTrial([[d] for d in data], [0.5, -0.25], True, True))
        added, counted = store.return_sum[data] - sums, store.return_count[data] - counts
        assert added.tolist() == ([0.5, -0.25] if recorded else [0.0, 0.0])
        assert counted.tolist() == ([1, 1] if recorded else [0, 0])


def test_the_value_split_learns_and_resumes_exactly(tmp_path):
    agent, env = trained(trials=30, seed=2, states={"split_by": ["reward", "value"]}, actions={"mode": "primitive"})
    assert agent.states_.store.return_count[: agent.n_data].sum() > 0
    agent.save(tmp_path / "model")
    loaded = ISSAgent.load(tmp_path / "model")
    straight = _rows(agent.train(env, 10))
    resumed = _rows(loaded.train(env, 10))
    assert resumed == straight and np.array_equal(loaded.q_, agent.q_)


def test_unset_thresholds_follow_the_first_trial_and_are_saved(tmp_path):
    # No eps, no variance threshold: nothing merges and nothing splits by prediction in the first
    # trial; after it both come from its steps (`issrl.learner.scales`), and a saved model keeps them.
    corridor = Corridor()
    agent = ISSAgent(corridor.observation_space, corridor.action_space)
    agent.train(corridor, 1)
    # Six steps of +0.5 on [0, 4] (weight 1/4): each 0.125 long, all six stored apart (eps 0 in the
    # first trial); eps = 2 x 0.125, variance threshold (0.1 x 0.125)^2.
    assert agent.n_data == 6
    scales = agent.states_.scales
    assert scales.eps == pytest.approx(0.25) and scales.variance_threshold == pytest.approx(1.5625e-4)
    env = PointRobot2D()
    agent = ISSAgent(env.observation_space, env.action_space, seed=1)
    agent.train(env, 5)
    agent.save(tmp_path / "model")
    loaded = ISSAgent.load(tmp_path / "model")
    assert loaded.states_.scales == agent.states_.scales and loaded.states_.store.eps == agent.states_.store.eps
    straight = _rows(agent.train(env, 5))
    resumed = _rows(loaded.train(env, 5))
    assert resumed == straight


def test_set_thresholds_are_used_as_given():
    agent, _ = trained(trials=2)
    assert agent.states_.scales is None and agent.states_.store.eps == POINT["states"]["eps"]


def learned_with_no_settings(env_id, seed, episodes):
    """`ISSAgent(env.observation_space, env.action_space)` trained on a gym task; per episode,
    whether it reached the goal, a termination before the time limit (the log's success is the
    registry's return threshold, -110 on MountainCar)."""
    env = gym.make(env_id)
    agent = ISSAgent(env.observation_space, env.action_space, seed=seed)
    steps = np.array(agent.train(env, episodes).steps)
    return agent, (steps < env.spec.max_episode_steps).astype(float)


@pytest.mark.slow
def test_mountain_car_is_learned_with_no_settings():
    # Before the thresholds followed the data, the defaults kept MountainCar in one state and
    # learned nothing. Seed 5 (measured; README's "The motion split's cuts bind" has 40 seeds,
    # median 39 episodes to 80 %, tile coding 46) first has 80 % of 20 episodes at episode 25 and
    # 97 % over episodes 31-120, with 12 states; the motion split splits and policy A does not.
    agent, success = learned_with_no_settings("MountainCar-v0", seed=5, episodes=120)
    assert success[:10].mean() <= 0.3
    assert trials_to_success(success, 0.8) <= 50 and success[30:].mean() >= 0.9 and 1 < agent.n_states <= 30
    assert agent.states_.splits["M"] > 0 and agent.states_.splits["A"] == 0


@pytest.mark.slow
def test_acrobot_is_learned_with_no_settings():
    # Policy A and B and the value split reached 80 % on 14 of 20 seeds (median 341 episodes); the
    # defaults, with the motion split in policy A's place and its cuts binding, on 40 of 40 (median
    # 34; docs/research-log.md, "The motion split's cuts bind"). Seed 12 (measured): 80 % of 20 episodes at
    # episode 33, every episode from 31 to 100 a success.
    agent, success = learned_with_no_settings("Acrobot-v1", seed=12, episodes=100)
    assert success[:10].mean() <= 0.3
    assert trials_to_success(success, 0.8) <= 45 and success[50:].mean() >= 0.95
    assert agent.states_.splits["M"] >= 1


@pytest.mark.slow
def test_the_point_task_is_learned_with_no_settings_the_walls_cut_by_the_motion_split():
    # On the point task every primitive moves the point one way everywhere, so no rate reverses;
    # what the motion split cuts is where a primitive's motion stops, at a wall, which policy A's
    # misfit cut before. Without those stops (reversals only) the defaults scored a mean 0.14 over
    # seeds 0-9 and kept one state on 8; with them 0.68 (policy A's 0.66), but over seeds 0-19
    # 0.56 against policy A's 0.76, each seed all or nothing (README). Seed 0 (measured, with
    # the motion cuts binding and the environment's reward): the first success at trial 8, every
    # one of the last 50, 2 states.
    env = PointRobot2D()
    agent = ISSAgent(env.observation_space, env.action_space, seed=0)
    success = np.array(agent.train(env, 300).success, dtype=float)
    assert success[:5].mean() == 0 and success[-50:].mean() >= 0.9
    assert agent.n_states <= 10 and agent.states_.splits["M"] >= 1 and agent.states_.splits["A"] == 0


def test_given_the_velocity_s_sign_as_its_states_the_learner_s_values_learn_mountain_car():
    # The gym tasks' swap test (docs/research-log.md, "Given the velocity's sign, the values learn"): the
    # defaults' Q-learning, macro actions and backward replay over two states, v <= 0 and v > 0,
    # the cut no split test of the learner finds, with the paper's rewards and the goal as a
    # termination (the registry's -110 otherwise). Seed 0 (measured): 80 %
    # of 20 episodes at episode 25, every episode from then on; the partition policy A learned took
    # 43, tile coding 41. With the environment's reward the same two states take 111 (F43).
    class VelocitySign:
        n_states = 2

        def state(self, s):
            return int(s[1] > 0)

    env = gym.make("MountainCar-v0")
    agent = ISSAgent(env.observation_space, env.action_space, seed=0, task=TaskFacts(success_when="terminated"),
                     config=ISSConfig(states=FixedGridConfig(VelocitySign()), values=ValuesConfig(rewards=PaperRewards())))
    success = np.array(agent.train(env, 60).success, dtype=float)
    assert success[:10].mean() <= 0.3
    assert trials_to_success(success, 0.8) <= 30 and success[-20:].mean() >= 0.9


def test_a_time_cost_charges_every_control_step_of_an_action_by_hand():
    """Corridor from x = 0.25 by +0.5 a step over bins of width 1: forward crosses bins 0, 1 and 2
    in two steps each, the last step reaching the goal (x = 3.25). With a cost of 0.1 a step and
    gamma 0.9 per step, an action of two steps pays -0.1 (1 + 0.9) = -0.19:
    Q(0, 0) = 0.25 (-0.19 + 0.9**2 * 0) = -0.0475 = Q(1, 0), and Q(2, 0) = 0.25 (1 - 0.19) = 0.2025."""

    env = Corridor(n_actions=2)
    config = ISSConfig(
        states=FixedGridConfig(UniformGrid(low=(0.0,), high=(4.0,), bins=4)),
        values=ValuesConfig(alpha=0.25, rewards=TimeRewards(gamma=0.9, goal=1.0, failure=0.0, step_cost=0.1),
                            replay_backward=False),
        actions=ActionsConfig(epsilon=0.0),
    )
    agent = ISSAgent(env.observation_space, env.action_space, config=config)
    agent.train(env, 0)
    agent.values_.q[:, 1] = -10.0  # backward is never chosen
    agent.train(env, 1)
    assert agent.q_[:3, 0] == pytest.approx([-0.0475, -0.0475, 0.2025])


def test_a_cut_primitive_goes_on_while_within_the_margin_by_hand():
    """Offered values (0.5, 0.45, 0.3): primitive 1, cut in its own state after moving the output by
    1, goes on with a margin of 0.1 (0.45 >= 0.5 - 0.1) but not with 0.01 (then the best, 0); in
    another state, without a margin, or having moved no more than `moved`, the choice is fresh."""
    from issrl.learner import LostObjects
    from issrl.learner.action_generation import ActionGenerator, Macro
    from issrl.learner.values import QValues

    values = QValues(n_states=2, n_primitives=3, initial_q=0.0, with_targets=False)
    values.q[0] = [0.5, 0.45, 0.3]
    s, rng = np.zeros(1), np.random.default_rng(0)

    def choose(margin, state, moved=0.5):
        persist = None if margin is None else Persist(margin=margin, moved=moved)
        generator = ActionGenerator(ActionsConfig(persist=persist), 3, LostObjects(()), Norm(np.ones(1), np.ones(1, dtype=bool)))
        two_states = FixedStates(UniformGrid((0.0,), (1.0,), bins=2))
        return generator.choose(values, two_states, state, s, rng, explore=True, previous=Macro(0, 1, np.ones(1), steps=60)).action

    assert choose(0.1, 0) == 1
    assert choose(0.01, 0) == 0
    assert choose(None, 0) == 0
    assert choose(0.1, 0, moved=1.0) == 0
    values.q[1] = [0.5, 0.45, 0.3]
    assert choose(0.1, 1) == 0

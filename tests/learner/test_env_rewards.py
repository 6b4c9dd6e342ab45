"""The environment's own rewards as the learner's objective, success as a report apart from it, and
untried actions first where no value is known to be optimistic (issue 43). The success rules
themselves are tested by hand in tests/experiments/test_compare_any_task.py."""

import gymnasium as gym
import numpy as np
import pytest

from issrl.learner import ISSAgent, named_learner
from issrl.learner.action_generation import ActionGenerator
from issrl.learner.config import ActionsConfig, ISSConfig, ValuesConfig
from issrl.learner.facts import LostObjects, TaskFacts
from issrl.baselines import UniformGrid
from issrl.learner.rewards import EnvRewards, PaperRewards
from issrl.learner.states import FixedStates
from issrl.learner.values import KNOWN_AFTER, QValues
from issrl.trials import return_rule
from tests.tasks import Pit

ONE_STATE = FixedStates(UniformGrid((0.0,), (1.0,), bins=1))


# ---------------------------------------------------------------- by hand
def test_an_action_earns_its_steps_rewards_discounted_per_step_by_hand():
    rewards = EnvRewards(gamma=0.9)
    assert rewards.reward(False, False, [1.0, -2.0, 3.0]) == pytest.approx(1.0 - 0.9 * 2.0 + 0.81 * 3.0)
    assert rewards.reward(True, True, [0.0]) == 0.0  # what the environment paid, not a goal's reward
    assert rewards.discount(3) == pytest.approx(0.729)


def test_the_default_learner_maximises_the_environment_s_return():
    assert isinstance(ISSConfig().values.rewards, EnvRewards)
    assert named_learner("iss") == ISSConfig()
    assert ValuesConfig().untried_first and not ValuesConfig(rewards=PaperRewards()).untried_first


def test_an_untried_action_s_first_update_sets_its_value_and_it_does_not_bootstrap_by_hand():
    values = QValues(n_states=1, n_primitives=2, initial_q=0.0, with_targets=False, track_tried=True)
    values.update(0, 0, reward=4.0, next_value=0.0, alpha=0.25, gamma=0.9, terminal=True)
    assert values.q[0].tolist() == [4.0, 0.0]  # alpha 1 on the first update
    values.update(0, 0, reward=8.0, next_value=0.0, alpha=0.25, gamma=0.9, terminal=True)
    assert values.q[0, 0] == pytest.approx(5.0)  # 4 + 0.25 (8 - 4)
    values.q[0, 1] = 100.0  # an untried action's value is not the state's
    assert values.best(0, np.arange(2)) == pytest.approx(5.0)


def test_a_new_state_has_tried_what_one_of_its_old_states_tried_by_hand():
    values = QValues(n_states=2, n_primitives=2, initial_q=0.0, with_targets=False, track_tried=True)
    values.update(0, 0, 1.0, 0.0, 0.5, 0.9, True)
    values.update(1, 1, 1.0, 0.0, 0.5, 0.9, True)
    # Old state 0 goes wholly to new state 0; old state 1 splits into new states 1 and 2.
    values.transfer(np.array([[3, 0, 0], [0, 2, 1]]))
    assert values.tried.tolist() == [[True, False], [False, True], [False, True]]


def test_an_untried_action_comes_first_only_when_exploring():
    values = QValues(n_states=1, n_primitives=3, initial_q=0.0, with_targets=False, track_tried=True)
    values.update(0, 1, 5.0, 0.0, 0.5, 0.9, True)
    values.update(0, 2, -1.0, 0.0, 0.5, 0.9, True)
    chooser = ActionGenerator(ActionsConfig(epsilon=0.0), 3, LostObjects(), np.ones(1))
    rng = np.random.default_rng(0)
    s = np.zeros(1)
    assert chooser.choose(values, ONE_STATE, 0, s, rng, explore=True).action == 0
    assert chooser.choose(values, ONE_STATE, 0, s, rng, explore=False).action == 1


class Lacking(FixedStates):
    """One state whose space lacks `shortfall` visits of each primitive for a cut it waits for."""

    def __init__(self, shortfall: list[float]) -> None:
        super().__init__(UniformGrid((0.0,), (1.0,), bins=1))
        self.shortfall = np.array(shortfall)

    def lacking(self, state: int) -> np.ndarray | None:
        return self.shortfall


def test_a_primitive_the_state_space_lacks_visits_of_comes_after_the_untried_and_before_the_greedy():
    values = QValues(n_states=1, n_primitives=3, initial_q=0.0, with_targets=False, track_tried=True)
    values.update(0, 1, 5.0, 0.0, 0.5, 0.9, True)
    values.update(0, 2, -1.0, 0.0, 0.5, 0.9, True)
    chooser = ActionGenerator(ActionsConfig(epsilon=0.0), 3, LostObjects(), np.ones(1))
    rng, s = np.random.default_rng(0), np.zeros(1)
    assert chooser.choose(values, Lacking([0.0, 0.0, 40.0]), 0, s, rng, explore=True).action == 0, "untried first"
    values.update(0, 0, 1.0, 0.0, 0.5, 0.9, True)
    assert chooser.choose(values, Lacking([10.0, 0.0, 40.0]), 0, s, rng, explore=True).action == 2, "lacking most"
    assert chooser.choose(values, Lacking([10.0, 0.0, 40.0]), 0, s, rng, explore=False).action == 1, "greedy"
    assert chooser.choose(values, Lacking([0.0, 0.0, 0.0]), 0, s, rng, explore=True).action == 1, "none lacking"


def test_a_positive_reward_makes_actions_not_yet_known_optimistic_by_hand():
    values = QValues(n_states=1, n_primitives=2, initial_q=0.0, with_targets=False, track_tried=True)
    values.see_reward(-1.0, EnvRewards(gamma=0.9), terminated=False)
    values.see_reward(2.0, PaperRewards(), terminated=False)
    values.see_reward(5.0, EnvRewards(gamma=0.9), terminated=True)  # a goal's reward, as the point task's
    assert values.optimism is None, "no positive reward of the environment's own on a step that went on yet"
    values.see_reward(0.5, EnvRewards(gamma=0.9), terminated=False)
    values.see_reward(1.0, EnvRewards(gamma=0.9), terminated=False)
    values.see_reward(0.2, EnvRewards(gamma=0.9), terminated=False)
    assert values.optimism == pytest.approx(10.0)  # the largest, 1, over 1 - 0.9
    for _ in range(KNOWN_AFTER - 1):
        values.update(0, 0, 3.0, 0.0, 1.0, 0.9, True)
    assert values.best(0, np.arange(2)) == pytest.approx(10.0), "neither action known yet"
    chooser = ActionGenerator(ActionsConfig(epsilon=0.0), 2, LostObjects(), np.ones(1))
    assert {chooser.choose(values, ONE_STATE, 0, np.zeros(1), np.random.default_rng(k), explore=True).action
            for k in range(8)} == {0, 1}, "19 uses: action 0 is still tried as if unknown"
    values.update(0, 0, 30.0, 0.0, 1.0, 0.9, True)
    assert values.best(0, np.arange(2)) == pytest.approx(30.0), "known after 20 uses, and above the bound"
    values.update(0, 0, 3.0, 0.0, 1.0, 0.9, True)
    assert values.best(0, np.arange(2)) == pytest.approx(10.0), "action 1, unknown, is worth the bound"
    assert chooser.choose(values, ONE_STATE, 0, np.zeros(1), np.random.default_rng(0), explore=True).action == 1
    again = QValues.from_arrays(values.arrays(), 2, 0.0, 1, False, track_tried=True)
    assert again.optimism == pytest.approx(10.0)


def test_without_tracking_what_was_tried_no_value_is_optimistic():
    values = QValues(n_states=1, n_primitives=2, initial_q=0.0, with_targets=False, track_tried=False)
    values.see_reward(1.0, EnvRewards(gamma=0.9), terminated=False)
    assert values.optimism is None and "optimism" not in values.arrays()


# ---------------------------------------------------------------- learning
def _pit_runs(config: ISSConfig, success_when: str) -> list[list[int]]:
    """Steps of the last 10 of 30 trials on the pit, seeds 0-4."""
    env = Pit()
    found = []
    for seed in range(5):
        agent = ISSAgent(env.observation_space, env.action_space, config=config,
                         task=TaskFacts(success_when=success_when), seed=seed)
        found.append(agent.train(env, 30).steps[-10:])
    return found


def test_where_termination_is_failure_the_default_learns_to_keep_away_from_it():
    """The pit pays while it goes on, so the tie split acts; but the step into the pit is worth
    less than keeping away wherever it was taken, no tie is in sight, and exploration does not
    make up that step's visits for the tie's test (docs/research-log.md F61): the learner keeps
    away from about the 20th trial on."""
    assert _pit_runs(ISSConfig(), "return>=30") == [[30] * 10] * 5


def test_the_paper_s_scheme_with_termination_as_the_goal_learns_to_fall():
    """What the learner did before the environment's rewards were its default: it pays itself +1
    for any termination, so on the pit it jumps in."""
    paper = named_learner("iss", {"values": {"rewards": {"scheme": "paper"}}})
    assert _pit_runs(paper, "terminated") == [[2] * 10] * 5


def test_with_no_rule_given_success_is_the_environment_s_registry_threshold_else_a_termination():
    assert TaskFacts().success_rule(gym.make("CartPole-v1")) == "return>=475"
    assert TaskFacts().success_rule(gym.make("MountainCar-v0")) == "return>=-110"
    assert TaskFacts().success_rule(Pit()) == "terminated"  # not registered: no threshold
    assert TaskFacts(success_when="terminated").success_rule(gym.make("CartPole-v1")) == "terminated"
    assert TaskFacts(success_when=return_rule(475.0)).success_when == "return>=475"


def test_a_pole_that_falls_is_no_success_with_no_task_given():
    env = gym.make("CartPole-v1")
    log = ISSAgent(env.observation_space, env.action_space, seed=0).train(env, 5)
    assert not any(log.success) and max(log.steps) < 475


@pytest.mark.parametrize(("override", "listed"), [
    ({"values": {"rewards": {"schem": "paper"}}}, "'values.rewards.scheme'"),
    ({"states": {"strategyy": "fixed"}}, "'states.strategy'"),
])
def test_an_unknown_setting_lists_the_names_that_choose_a_part_among_the_known(override, listed):
    with pytest.raises(ValueError, match=listed):
        named_learner("iss", override)

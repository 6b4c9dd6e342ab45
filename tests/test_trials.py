"""The trial protocol (`issrl.trials`): a budget of trials or of environment steps, for every learner."""

import pytest

from issrl.baselines import DQNAgent, PPOAgent, SarsaLambdaAgent, TileCoder
from issrl.learner import ISSAgent
from issrl.trials import budget
from tests.baselines.test_dqn import SMALL as DQN_SMALL
from tests.baselines.test_dqn import _corridor, needs_dqn
from tests.baselines.test_ppo import SMALL as PPO_SMALL


def _learner(name: str):
    env = _corridor()
    if name == "iss":
        return env, ISSAgent(env.observation_space, env.action_space, seed=0)
    coder = TileCoder(env.observation_space.low, env.observation_space.high, tiles=4, tilings=2)
    return env, SarsaLambdaAgent(coder, env.action_space, seed=0, success_when="terminated")


@pytest.mark.parametrize("name", ["iss", "tilecoding"])
def test_a_step_budget_runs_trials_until_it_is_spent_the_last_to_its_end(name):
    env, agent = _learner(name)
    log = agent.train(env, steps=100)
    assert sum(log.steps) >= 100 > sum(log.steps[:-1])
    assert agent.trials_done_ == len(log)
    assert agent.train(env, steps=0).trial == []


@needs_dqn
@pytest.mark.parametrize("make", [lambda env: DQNAgent(env, seed=0, **DQN_SMALL),
                                  lambda env: PPOAgent(env, seed=0, **PPO_SMALL)], ids=["dqn", "ppo"])
def test_the_deep_baselines_take_a_step_budget_too(make):
    env = _corridor()
    agent = make(env)
    log = agent.train(env, steps=150)
    assert sum(log.steps) >= 150 > sum(log.steps[:-1])
    assert agent.train(env, trials=2).trial == [len(log), len(log) + 1]


@pytest.mark.parametrize(("trials", "steps", "message"), [
    (None, None, "give trials or steps"), (3, 100, "give trials or steps"),
    (None, -1, "steps=-1"), (None, 2.5, "steps=2.5"), (-2, None, "trials=-2"),
])
def test_a_bad_budget_is_named(trials, steps, message):
    with pytest.raises(ValueError, match=message):
        budget(trials, steps)
    env = _corridor()
    with pytest.raises(ValueError, match=message):
        ISSAgent(env.observation_space, env.action_space).train(env, trials, steps=steps)

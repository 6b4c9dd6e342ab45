"""The merge radius that follows the data refines while the space is one state and the data stop
growing (`issrl.learner.segmented`, docs/research-log.md F43)."""

import gymnasium as gym
import numpy as np

from issrl.learner import ISSAgent, named_learner
from tests.tasks import Flicker


def _per_trial(agent: ISSAgent, env: gym.Env, trials: int) -> list[tuple[int, int, float]]:
    """(data, states, merge radius) after each trial."""
    found = []
    for _ in range(trials):
        agent.train(env, 1)
        found.append((agent.states_.n_data, agent.n_states, agent.states_.scales.eps))
    return found


def test_a_trial_that_adds_no_datum_to_one_state_halves_the_radius_and_no_other_does():
    # Flicker's two readings, whatever the action: its data soon stop growing, the space stays one
    # state, and each trial that adds nothing halves the radius the first trial gave.
    env = Flicker(lost=False)
    rows = _per_trial(ISSAgent(env.observation_space, env.action_space, seed=0), env, 8)
    halved = 0
    for (data_before, _, eps_before), (data, states, eps) in zip(rows, rows[1:]):
        assert states == 1
        if data == data_before:
            assert eps == eps_before / 2
            halved += 1
        else:
            assert eps == eps_before
    assert halved >= 3


def test_a_given_radius_is_never_refined():
    env = Flicker(lost=False)
    given = named_learner("iss", {"states": {"eps": 0.05}})
    rows = _per_trial(ISSAgent(env.observation_space, env.action_space, config=given, seed=0), env, 6)
    assert {eps for _, _, eps in rows} == {0.05}


def test_cartpole_with_no_settings_refines_its_radius_splits_and_balances_longer():
    # Its first trials last about ten steps, which a radius of two median steps folds into some
    # twenty data and one state, a primitive repeated until the pole falls (return 9.5). Seeds 0-2
    # (measured): 2-5 states after 80 episodes (the first tie's test waits for 300 visits of each
    # primitive, F61), mean returns 9.2-9.4 over the first 10 and 304-353 over the last 20.
    env = gym.make("CartPole-v1")
    last = []
    for seed in range(3):
        agent = ISSAgent(env.observation_space, env.action_space, seed=seed)
        returns = agent.train(env, 80).env_return
        assert agent.n_states >= 2 and np.mean(returns[:10]) < 12
        last.append(np.mean(returns[-20:]))
    assert np.mean(last) >= 200


def test_a_saved_run_refines_as_the_run_it_was_saved_from(tmp_path):
    env = Flicker(lost=False)
    agent = ISSAgent(env.observation_space, env.action_space, seed=0)
    agent.train(env, 3)
    agent.save(tmp_path / "model")
    loaded = ISSAgent.load(tmp_path / "model")
    assert _per_trial(loaded, env, 4) == _per_trial(agent, env, 4)

"""The scripted ceiling, run trial by trial like a learner."""

import gymnasium as gym

import issrl
from issrl.baselines import ScriptedAgent


def test_scores_the_easy_starts_and_learns_nothing():
    env = gym.make(issrl.SOCCER_ENV_ID, start="easy")
    log = ScriptedAgent(seed=0).train(env, 8)
    assert sum(log.success) >= 7
    assert set(log.n_states) == {0}

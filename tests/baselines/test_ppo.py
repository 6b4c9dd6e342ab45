"""The PPO baseline (Stable-Baselines3): trial budget, learning (seeded starts and determinism:
test_sb3_trials.py)."""

import sys

import numpy as np
import pytest

from issrl.baselines import PPOAgent
from tests.baselines.test_dqn import _corridor, needs_dqn
from tests.tasks import Corridor

SMALL = {"n_steps": 128, "batch_size": 32, "n_epochs": 4, "gamma": 0.9, "learning_rate": 3e-3, "net_arch": (32,),
         "success_when": "terminated"}
"""Short rollouts, so that a few hundred steps already update the policy."""


@needs_dqn
def test_runs_exactly_the_trial_budget_and_logs_each_trial():
    env = _corridor()
    agent = PPOAgent(env, seed=0, **SMALL)
    log = agent.train(env, 5)
    assert log.trial == [0, 1, 2, 3, 4] and agent.trials_done_ == 5
    assert agent.train(env, 2).trial == [5, 6]
    assert agent.size == sum(p.numel() for p in agent.model_.policy.parameters()) > 0


@needs_dqn
@pytest.mark.slow
def test_learns_the_short_way_along_the_corridor():
    # Four steps of +0.25 reach the goal; a random walk gets there too, in many more steps.
    env = Corridor(length=2.0, step=0.25, start=0.0, n_actions=2, max_steps=40)
    agent = PPOAgent(env, seed=0, **SMALL)
    log = agent.train(env, 150)
    assert np.mean(log.success[-30:]) == 1.0
    assert np.mean(log.steps[-30:]) <= 5 < np.mean(log.steps[:10])
    assert agent.act(np.array([0.0], dtype=np.float32)) == 0


def test_a_missing_stable_baselines3_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "stable_baselines3", None)  # import fails as if not installed
    with pytest.raises(ImportError, match=r'pip install "issrl\[dqn\]"'):
        PPOAgent(_corridor())

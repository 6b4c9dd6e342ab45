"""The DQN baseline (Stable-Baselines3): trial budget, no logger left behind, learning (seeded starts
and determinism: test_sb3_trials.py)."""

import importlib.util
import sys
import tempfile

import numpy as np
import pytest

from issrl.baselines import DQNAgent
from tests.tasks import Corridor

needs_dqn = pytest.mark.skipif(
    importlib.util.find_spec("stable_baselines3") is None or importlib.util.find_spec("torch") is None,
    reason='the DQN extra is not installed: pip install "issrl[dqn]" (the CPU build of torch: README, Development)',
)

# gamma 0.9: at 0.99 the values of neighbouring positions differ by 1 % and this small network,
# after learning the corridor, lost it again (seed 0: 100 % then 0 % success).
SMALL = {
    "gamma": 0.9, "learning_rate": 1e-3, "buffer_size": 5_000, "learning_starts": 100, "batch_size": 32, "train_freq": 1,
    "target_update_interval": 100, "exploration_steps": 1_000, "net_arch": (32,), "success_when": "terminated",
}


def _corridor() -> Corridor:
    # From x = 0, ten steps of +0.1 reach the goal x >= 1; a random walk rarely does in 40 steps.
    return Corridor(length=2.0, step=0.1, start=0.0, n_actions=2, max_steps=40)


@needs_dqn
def test_runs_exactly_the_trial_budget_and_logs_each_trial():
    env = _corridor()
    agent = DQNAgent(env, seed=0, **SMALL)
    log = agent.train(env, 5)
    assert len(log) == 5 and log.trial == [0, 1, 2, 3, 4]
    assert all(steps <= 40 for steps in log.steps)
    assert agent.trials_done_ == 5
    assert agent.train(env, 2).trial == [5, 6]


@needs_dqn
def test_training_leaves_no_logger_folder_behind(tmp_path, monkeypatch):
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    env = _corridor()
    DQNAgent(env, seed=0, **SMALL).train(env, 2)
    assert list(tmp_path.iterdir()) == []


@needs_dqn
@pytest.mark.slow
def test_learns_to_walk_the_corridor():
    env = _corridor()
    agent = DQNAgent(env, seed=0, **SMALL)
    log = agent.train(env, 150)
    success = np.array(log.success, dtype=float)
    assert success[:10].mean() <= 0.5
    assert success[-30:].mean() >= 0.9
    assert np.mean(log.steps[-30:]) < 15
    assert agent.act(np.array([0.0], dtype=np.float32)) == 0


def test_a_missing_stable_baselines3_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "stable_baselines3", None)  # import fails as if not installed
    with pytest.raises(ImportError, match=r'pip install "issrl\[dqn\]"'):
        DQNAgent(_corridor())

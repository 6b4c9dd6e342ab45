"""The trial protocol of the Stable-Baselines3 baselines (`issrl.baselines.sb3_trials`), DQN and PPO
alike: each trial resets with the shared trial seed, and the same seed gives the same run."""

import pytest

from issrl.baselines import DQNAgent, PPOAgent
from issrl.seeding import trial_seed
from tests.baselines.test_dqn import SMALL as SMALL_DQN
from tests.baselines.test_dqn import _corridor, needs_dqn
from tests.baselines.test_ppo import SMALL as SMALL_PPO
from tests.tasks import Corridor

AGENTS = pytest.mark.parametrize(("agent", "settings"), [(DQNAgent, SMALL_DQN), (PPOAgent, SMALL_PPO)],
                                 ids=["dqn", "ppo"])


@needs_dqn
@AGENTS
def test_each_trial_resets_with_the_shared_trial_seed(monkeypatch, agent, settings):
    env = _corridor()
    seen = []
    original = Corridor.reset

    def spy(self, *, seed=None, options=None):
        seen.append(seed)
        return original(self, seed=seed, options=options)

    monkeypatch.setattr(Corridor, "reset", spy)
    agent(env, seed=4, **settings).train(env, 3)
    assert seen[:3] == [trial_seed(4, t) for t in range(3)]


@needs_dqn
@AGENTS
def test_same_seed_same_run(agent, settings):
    logs = [agent(_corridor(), seed=1, **settings).train(None, 8) for _ in range(2)]
    assert logs[0].steps == logs[1].steps and logs[0].success == logs[1].success

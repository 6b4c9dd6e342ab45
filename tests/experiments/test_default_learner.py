"""The default learner (`DEFAULT_LEARNER`) learns the soccer task: a short seeded run on `easy` starts."""

import numpy as np
import pytest

from issrl.experiments.config import DEFAULT_LEARNER, ShootConfig
from issrl.experiments.contenders import TASKS, build_learner


@pytest.mark.slow
def test_the_default_learner_learns_easy_shots_with_few_states():
    # Random play scores about 8 % of easy starts (docs/environment.md). The default learner scores
    # most of its first 300 trials in one cell, builds its grid from them, dips while the grid's
    # values start afresh and scores nearly every shot again by trial 500, within 20 states (seed 1
    # scored 91, 100, 100, 74, 100 % per 100 trials, 12 states).
    task = TASKS["soccer-easy"]
    env = task.make_env()
    agent = build_learner(DEFAULT_LEARNER, task, env, seed=1)
    success = np.array(agent.train(env, 500).success, dtype=float)
    env.close()
    assert success[:300].mean() >= 0.85 and agent.states_.built
    assert success[-100:].mean() >= 0.9
    assert 2 <= agent.n_states <= 20


def test_the_default_learner_prices_endless_acting_below_failing():
    # With a cost per control step, acting forever is worth -step_cost / (1 - gamma). At or above
    # the failure reward (-1), idling to the time limit is as good as trying, and on `paper` starts,
    # where one state holds everything, the learner idled (docs/research-log.md, "Actions that outlast the step cap").
    rewards = ShootConfig().agent_config().values.rewards
    assert rewards.scheme == "time"
    assert -rewards.step_cost / (1.0 - rewards.gamma) == pytest.approx(-2.0)
    assert -rewards.step_cost / (1.0 - rewards.gamma) < rewards.failure

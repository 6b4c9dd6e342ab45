"""The default learner (`iss`) learns the soccer task: a short seeded run on `easy` starts."""

import numpy as np
import pytest

from issrl.experiments.contenders import TASKS, build_learner


@pytest.mark.slow
def test_the_default_learner_learns_easy_shots_with_few_states():
    # Random play scores about 8 % of easy starts (README, calibration); the default learner
    # scores most of the first 100 and nearly all of the next, with a handful of states.
    task = TASKS["soccer-easy"]
    env = task.make_env()
    agent = build_learner("iss", task, env, seed=1)
    success = np.array(agent.train(env, 200).success, dtype=float)
    env.close()
    assert success[-100:].mean() >= 0.9
    assert agent.n_states <= 20

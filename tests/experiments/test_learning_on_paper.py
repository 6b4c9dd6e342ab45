"""The default learner rises past what random play and forward score on `paper` starts, and holds.

The default preset's seeded run with the default learner (`iss-action-cuts`: one cell for 300
trials, then the grid of the axis cuts their returns support that the action needs, with each lost
object's side; values afresh). Seed 0 is the first seed, not a chosen one: it ends at 58.5 % over
the last 200 trials, where the seeds' mean is about 30 % (README, "Results").
"""

import numpy as np
import pytest

from issrl.experiments.calibration import success_rate
from issrl.experiments.config import DEFAULT_LEARNER
from issrl.experiments.contenders import TASKS, build_learner

TRIALS, HELD, BLOCK = 1500, 500, 100


@pytest.mark.slow
def test_the_default_learner_rises_well_past_random_and_forward_on_paper_starts_and_holds():
    task = TASKS["soccer-paper"]
    env = task.make_env()
    agent = build_learner(DEFAULT_LEARNER, task, env, seed=0)
    success = np.array(agent.train(env, TRIALS).success, dtype=float)
    env.close()
    # The two policies that learn nothing, on as many seeded `paper` starts.
    random_play = success_rate("random", "paper", HELD).success_rate
    forward = success_rate("forward", "paper", HELD).success_rate
    first, held = success[:BLOCK].mean(), success[-HELD:].mean()
    assert held >= 3.0 * random_play and held >= 2.0 * forward, (held, random_play, forward)
    assert held >= first + 0.05, (first, held)  # it rises from where it started
    blocks = success[-HELD:].reshape(-1, BLOCK).mean(axis=1)
    assert blocks.min() > forward, blocks  # and holds: no block of the last 500 falls to forward's
    assert agent.n_states <= 50

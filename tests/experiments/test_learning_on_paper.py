"""A learner of its own states rises past what random play and forward score on `paper` starts.

The default preset's short seeded run of the learner issue. The default learner does not do it: it
ends with one state pushing forward, what forward alone scores (docs/research-log.md, "The default learner").
`iss-oblique` (policy B crediting whole trials and cutting along the alignment, at most 50 states)
does, modestly: 13.2 % over the last 200 trials, the mean of seeds 0-9, against the reactive
ceiling's 84.7 % (docs/research-log.md, "Policy B along the alignment of ball and goal"). `iss-return-grid` (one
cell for 300 trials, then the grid of axis cuts their returns support, values afresh) does more:
20.15 % (docs/research-log.md, "States from the returns"). Seed 0 is the first seed, not a chosen one: it ends at
13.5 % and 20.5 %, near the seeds' medians of 12.2 % and 20.25 %.
"""

import numpy as np
import pytest

from issrl.experiments.calibration import success_rate
from issrl.experiments.contenders import TASKS, build_learner

TRIALS, HELD, BLOCK = 1500, 500, 100


@pytest.mark.slow
@pytest.mark.parametrize("learner", ["iss-oblique", "iss-return-grid"])
def test_a_learner_of_its_states_rises_well_past_random_and_forward_on_paper_starts_and_holds(learner):
    task = TASKS["soccer-paper"]
    env = task.make_env()
    agent = build_learner(learner, task, env, seed=0)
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

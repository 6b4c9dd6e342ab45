"""A learner of its own states rises past what random play and forward score on `paper` starts.

The default preset's short seeded run of the learner issue, with the default learner
(`iss-action-cuts`: one cell for 300 trials, then the grid of the axis cuts their returns support
less those across which the return only shifts, and each lost object's side; values afresh):
29.7 % over the last 200 trials, the mean of seeds 0-29, against the reactive ceiling's 84.7 %
(README, "The cuts the action needs"). `iss-oblique` (policy B crediting whole trials and cutting
along the alignment, at most 50 states), a learner of the paper's own split rules, does it
modestly: 13.2 % over seeds 0-9 (docs/research-log.md, "Policy B along the alignment of ball and
goal"). Seed 0 is the first seed, not a chosen one: it ends at 58.5 % and 13.5 %, against the
seeds' medians of 27.5 % and 12.2 %.
"""

import numpy as np
import pytest

from issrl.experiments.calibration import success_rate
from issrl.experiments.config import DEFAULT_LEARNER
from issrl.experiments.contenders import TASKS, build_learner

TRIALS, HELD, BLOCK = 1500, 500, 100


@pytest.mark.slow
@pytest.mark.parametrize("learner", [DEFAULT_LEARNER, "iss-oblique"])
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

"""Behaviour cloning of the scripted shooter onto the five features."""

import numpy as np
import pytest

from issrl.experiments.calibration import success_rate
from issrl.experiments.cloning import EXPERT_SEED_BASE, clone_scripted, expert_demonstrations


def test_demonstrations_pair_each_observation_with_the_experts_primitive():
    features, actions = expert_demonstrations("easy", trials=2)
    assert features.shape == (len(actions), 5) and actions.min() >= 0 and actions.max() <= 6
    again, _ = expert_demonstrations("easy", trials=2)
    np.testing.assert_array_equal(features, again)


def test_the_same_seed_fits_the_same_clone():
    a, b = clone_scripted("easy", trials=3, seed=4), clone_scripted("easy", trials=3, seed=4)
    probe = np.random.default_rng(0).uniform([-1, 0, -1, 0, -0.5], [1, 0.3, 1, 0.3, 0.5], size=(50, 5))
    assert [a(p) for p in probe] == [b(p) for p in probe]


def test_the_clone_learns_the_easy_shots_on_seeds_it_never_saw():
    # 30 expert trials (seeds from EXPERT_SEED_BASE on); evaluated on seeds 0-39.
    assert EXPERT_SEED_BASE > 1000
    row = success_rate("clone", "easy", trials=40, clone_trials=30)
    assert row.success_rate >= 0.9


def test_bad_clone_budgets_are_named():
    with pytest.raises(ValueError, match="clone_trials=0"):
        success_rate("clone", "easy", trials=1, clone_trials=0)
    with pytest.raises(ValueError, match="trials=0"):
        expert_demonstrations("easy", trials=0)

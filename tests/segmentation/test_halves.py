"""The tests of whether two halves of a candidate split differ (policy B and the value split)."""

import numpy as np

from issrl.segmentation.halves import goal_shares_differ, returns_differ


def test_goal_shares_differ_by_the_gap_by_hand():
    # 1 of 10 against 5 of 10: a gap of 0.4; 1 of 10 against 3 of 10: 0.2.
    assert goal_shares_differ([[1, 9], [5, 5]], gap=0.3)
    assert not goal_shares_differ([[1, 9], [3, 7]], gap=0.3)
    # An empty half has share 0, not a division by zero.
    assert goal_shares_differ([[0, 0], [5, 5]], gap=0.5)


def test_returns_differ_by_ks():
    low, high = np.linspace(-1.0, -0.5, 20), np.linspace(0.0, 0.5, 20)
    assert returns_differ(low, high, p=0.001)
    assert not returns_differ(low, low + 0.01, p=0.001)

"""The tests of whether two halves of a candidate split differ (policy B and the U-Tree splits)."""

import numpy as np

from issrl.segmentation.halves import best_primitives_differ, goal_counts_differ, returns_differ


def test_fisher_on_goal_counts_by_hand():
    # [[0, 200], [8, 128]]: Fisher's exact p = 0.000635 (scipy); [[1, 9], [2, 8]]: p = 1.
    assert goal_counts_differ([[0, 200], [8, 128]], p=0.001)
    assert not goal_counts_differ([[0, 200], [8, 128]], p=0.0001)
    assert not goal_counts_differ([[1, 9], [2, 8]], p=0.5)


def test_returns_differ_by_ks():
    low, high = np.linspace(-1.0, -0.5, 20), np.linspace(0.0, 0.5, 20)
    assert returns_differ(low, high, p=0.001)
    assert not returns_differ(low, low + 0.01, p=0.001)


def test_best_primitives_must_differ_and_each_win_in_its_half():
    good, bad = np.linspace(0.4, 0.6, 10), np.linspace(-1.0, -0.8, 10)
    assert best_primitives_differ(({0: good, 1: bad}, {0: bad, 1: good}), p=0.01)
    # Both halves prefer primitive 0: no split, however much their values differ.
    assert not best_primitives_differ(({0: good, 1: bad}, {0: good + 1, 1: good}), p=0.01)
    # A half that has seen one primitive only cannot say what it prefers.
    assert not best_primitives_differ(({0: good}, {0: bad, 1: good}), p=0.01)
    # The other half's best never tried here: not a significant preference.
    assert not best_primitives_differ(({0: good, 2: bad}, {0: bad, 1: good}), p=0.01)

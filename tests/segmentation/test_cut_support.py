"""The axis cuts a run's returns support: returns to go, the two cross-validated ratings, and the cuts
the action needs."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from issrl.segmentation.cut_support import RecordedSteps, SupportedCut, needed_cuts, returns_to_go, supported_cuts


def test_returns_to_go_by_hand_over_two_trials():
    # Trial 0: two steps of cost 0.1, the second scores 1; trial 1: one step cut by the time limit,
    # worth endless acting (-2) past its end.
    rewards = np.array([-0.1, 0.9, -0.1])
    ends = np.array([False, True, True])
    tail = np.array([0.0, 0.0, -2.0])
    assert returns_to_go(rewards, ends, 0.5, tail) == pytest.approx([-0.1 + 0.5 * 0.9, 0.9, -0.1 + 0.5 * -2.0])
    with pytest.raises(ValueError, match="whole trials"):
        returns_to_go(rewards, np.array([False, True, False]), 0.5, tail)
    with pytest.raises(ValueError, match="one length"):
        returns_to_go(rewards, ends[:2], 0.5, tail)


def _grid_steps(returns_of, n=4000, seed=0):
    """Steps at uniform points of the unit square, primitives 0/1 at random, trials of 10 steps."""
    rng = np.random.default_rng(seed)
    points = rng.uniform(size=(n, 2))
    primitives = rng.integers(2, size=n)
    returns = returns_of(points, primitives) + rng.normal(0.0, 0.1, size=n)
    return RecordedSteps(points, primitives, np.arange(n) // 10, returns)


def test_a_cut_where_the_best_primitive_changes_is_found_by_both_ratings():
    steps = _grid_steps(lambda x, m: ((x[:, 0] > 0.5) == (m == 1)).astype(float))
    for criterion in ("gain", "fit"):
        first = supported_cuts(steps, 2, max_cells=4, criterion=criterion)[0]
        assert first.feature == 0 and abs(first.threshold - 0.5) < 0.03 and first.cells == 2


def test_a_cut_where_only_the_value_changes_is_fit_but_gains_nothing():
    steps = _grid_steps(lambda x, m: (x[:, 1] > 0.5).astype(float))
    fit = supported_cuts(steps, 2, max_cells=4, criterion="fit")
    assert fit[0].feature == 1 and abs(fit[0].threshold - 0.5) < 0.03
    assert supported_cuts(steps, 2, max_cells=4, criterion="gain") == []  # the same primitive is best on both sides


def test_both_ratings_by_hand_on_four_steps_per_trial():
    # Two identical trials (one per fold): at x = 0.2 primitive 0 returns 1 and primitive 1 returns
    # 0; at x = 0.8 the reverse. One cell rates both primitives 0.5 (argmax: primitive 0).
    points = np.array([[0.2], [0.2], [0.8], [0.8]] * 2)
    steps = RecordedSteps(points, np.array([0, 1, 0, 1] * 2), np.repeat([0, 1], 4), np.array([1.0, 0.0, 0.0, 1.0] * 2))
    # gain: per held-out fold, the two steps at 0.8 see 1 with primitive 1 instead of 0 with primitive 0.
    assert supported_cuts(steps, 2, max_cells=8, criterion="gain", prior=0.0) == [SupportedCut(0, 0.5, 4.0, 2)]
    # fit: per held-out fold, four squared errors of 0.5 become 0.
    assert supported_cuts(steps, 2, max_cells=8, criterion="fit", prior=0.0) == [SupportedCut(0, 0.5, 2.0, 2)]


def test_needed_cuts_by_hand_keep_a_change_of_ranking_and_drop_a_level_shift():
    # The four-step trials above: across x = 0.5 the primitives swap, so the refined means predict
    # each held-out step exactly where the one cell's primitive differences (none: both 0.5) over
    # each half's level (0.5) leave 0.25 per step: 1 per fold in each fold, kept at any level.
    points = np.array([[0.2], [0.2], [0.8], [0.8]] * 2)
    trials = np.repeat([0, 1], 4)
    swap = RecordedSteps(points, np.array([0, 1, 0, 1] * 2), trials, np.array([1.0, 0.0, 0.0, 1.0] * 2))
    cut = SupportedCut(0, 0.5, 2.0, 2)
    assert needed_cuts(swap, [cut], 2, min_t=100.0, prior=0.0) == [cut]
    # Both primitives return 0 on the left and 1 on the right: "fit" takes the cut (four errors of
    # 0.25 per fold become 0), but each half's level with the one cell's primitive differences
    # already predicts every step, so the ranking gains 0 and the cut is dropped.
    shift = RecordedSteps(points, np.array([0, 1, 0, 1] * 2), trials, np.array([0.0, 0.0, 1.0, 1.0] * 2))
    assert supported_cuts(shift, 2, max_cells=8, criterion="fit", prior=0.0) == [SupportedCut(0, 0.5, 2.0, 2)]
    assert needed_cuts(shift, [SupportedCut(0, 0.5, 2.0, 2)], 2, min_t=1.0, prior=0.0) == []


def test_of_a_grid_cut_both_ways_the_cut_where_the_best_primitive_changes_stays():
    # The best primitive changes across x = 0.5; the return rises by 2 across y = 0.5 for both.
    steps = _grid_steps(lambda x, m: ((x[:, 0] > 0.5) == (m == 1)) + 2.0 * (x[:, 1] > 0.5))
    grown = supported_cuts(steps, 2, max_cells=4, criterion="fit")
    assert sorted(cut.feature for cut in grown) == [0, 1]
    kept = needed_cuts(steps, grown, 2, min_t=1.0)
    assert [cut.feature for cut in kept] == [0] and abs(kept[0].threshold - 0.5) < 0.03
    with pytest.raises(ValueError, match="min_t=-1"):
        needed_cuts(steps, grown, 2, min_t=-1)


def test_a_feature_s_cuts_stop_at_its_bound_and_a_lower_level_keeps_weaker_cuts():
    # The return rises in steps along x (0, 1, 2, 3 at 0.25, 0.5, 0.75): fit cuts x again and again
    # (the candidates are quantile midpoints, so it refines near each step); with at most one cut
    # a feature it cuts x once, and nothing on y, whose returns are flat.
    steps = _grid_steps(lambda x, m: np.floor(4 * x[:, 0]))
    unbounded = supported_cuts(steps, 2, max_cells=16, criterion="fit")
    assert len(unbounded) >= 3 and {cut.feature for cut in unbounded} == {0}
    bounded = supported_cuts(steps, 2, max_cells=16, criterion="fit", max_per_feature=1)
    assert bounded == unbounded[:1]
    # A weak value step on y (0.01 against noise of 0.1, 20,000 steps) passes 2 standard errors
    # over the folds and not 4.
    weak = _grid_steps(lambda x, m: 0.01 * (x[:, 1] > 0.5), n=20_000, seed=1)
    assert supported_cuts(weak, 2, max_cells=4, criterion="fit") == []
    loose = supported_cuts(weak, 2, max_cells=4, criterion="fit", min_t=2.0)
    assert [cut.feature for cut in loose] == [1] and abs(loose[0].threshold - 0.5) < 0.05


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), max_cells=st.integers(1, 12), criterion=st.sampled_from(["fit", "gain"]))
def test_the_grown_grid_stays_within_its_cells_and_every_cut_helped(seed, max_cells, criterion):
    rng = np.random.default_rng(seed)
    n = 300
    steps = RecordedSteps(rng.uniform(-1, 1, size=(n, 3)), rng.integers(3, size=n), np.arange(n) // 7, rng.normal(size=n))
    cuts = supported_cuts(steps, 3, max_cells, criterion)
    assert all(cut.improvement > 0 and cut.cells <= max_cells for cut in cuts)
    assert [cut.cells for cut in cuts] == sorted({cut.cells for cut in cuts})  # each cut adds cells
    assert all(steps.points[:, cut.feature].min() < cut.threshold < steps.points[:, cut.feature].max() for cut in cuts)
    assert supported_cuts(steps, 3, max_cells, criterion) == cuts  # no randomness
    kept = needed_cuts(steps, cuts, 3, min_t=1.0)
    assert kept == [cut for cut in cuts if cut in kept]  # a sub-list, in the order found
    assert needed_cuts(steps, kept, 3, min_t=1.0) == kept  # what stays, stays


def test_bad_settings_are_named():
    steps = _grid_steps(lambda x, m: x[:, 0], n=20)
    with pytest.raises(ValueError, match="'best'"):
        supported_cuts(steps, 2, 4, criterion="best")
    with pytest.raises(ValueError, match="max_cells=0"):
        supported_cuts(steps, 2, 0)
    with pytest.raises(ValueError, match="prior=-1"):
        supported_cuts(steps, 2, 4, prior=-1.0)
    with pytest.raises(ValueError, match="min_t=-1"):
        supported_cuts(steps, 2, 4, min_t=-1.0)
    with pytest.raises(ValueError, match="max_per_feature=0"):
        supported_cuts(steps, 2, 4, max_per_feature=0)

"""The motion split (beyond the paper): cut a state where a primitive moves a sensor output both ways."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from issrl.segmentation.datastore import DataStore
from issrl.segmentation.motion import best_sign_cut
from issrl.segmentation.segmentation import Segmentation


def _motion_segmentation(rates, grid=8):
    """One primitive over a grid x0, x1 in [-1, 1] (grid x grid data) with sdot = rates(x)."""
    store = DataStore(np.ones(2), 1, eps=1e-6, beta=0.5, max_data=100_000)
    seg = Segmentation(store, variance_threshold=1e-4, prediction_threshold=9e-4, min_model_data=4, min_region_data=5,
                       min_outcome_support=3, min_goal_share_gap=0.3, max_states=50, rng=np.random.default_rng(0),
                       split_by=("motion",), fit_models=False)
    points = [np.array([a, b]) for a in np.linspace(-1.0, 1.0, grid) for b in np.linspace(-0.95, 0.95, grid)]
    for s in points:
        seg.add(0, s, rates(s))
    return seg, points


def test_a_state_is_cut_where_the_position_s_rate_changes_sign_by_hand():
    # MountainCar's x' = v: with sdot = (x1, -0.1) the first output rises for x1 > 0 and falls for
    # x1 < 0, on every datum (32 a side); the second always falls. The cut is along x1, midway
    # between its two grid values nearest 0 (-0.1357 and 0.1357): at 0.
    seg, points = _motion_segmentation(lambda s: np.array([s[1], -0.1]))
    splits = seg.motion_resegment(skip=set())
    assert [split.policy for split in splits] == ["M"] and seg.n_states == 2
    up = seg.classify(np.array([0.0, 0.5]))
    assert all((seg.classify(s) == up) == bool(s[1] > 0) for s in points)
    # Each state now moves each output one way: nothing more to cut.
    assert seg.motion_resegment(skip=set()) == []


def test_a_state_moved_one_way_or_at_random_is_not_cut():
    rng = np.random.default_rng(0)
    seg, _ = _motion_segmentation(lambda s: np.array([1.0 + s[0] ** 2, -0.5]))
    assert seg.motion_resegment(skip=set()) == [] and seg.n_states == 1
    # Signs at random: no axis threshold gives 90 % of them.
    seg, _ = _motion_segmentation(lambda s: rng.choice([-1.0, 1.0], size=2))
    assert seg.motion_resegment(skip=set()) == [] and seg.n_states == 1


def test_rates_too_small_to_be_told_from_noise_do_not_cut():
    # The second output rises at 1 where x1 > -0.5 and falls where x1 < -0.5 (a quarter of the
    # data): that cuts along x1. Falling at 0.001, under a tenth of the median |rate| (1), it does
    # not move, the rates that move all rise, and nothing is cut.
    for fall, cut in ((-1.0, True), (-0.001, False)):
        seg, points = _motion_segmentation(lambda s, fall=fall: np.array([1.0, 1.0 if s[1] > -0.5 else fall]))
        assert bool(seg.motion_resegment(skip=set())) == cut
    seg, points = _motion_segmentation(lambda s: np.array([1.0, 1.0 if s[1] > -0.5 else -1.0]))
    seg.motion_resegment(skip=set())
    falling = seg.classify(np.array([0.0, -0.9]))
    assert all((seg.classify(s) == falling) == bool(s[1] < -0.5) for s in points)


def test_skipped_states_and_the_state_cap_are_respected():
    seg, _ = _motion_segmentation(lambda s: np.array([s[1], -0.1]))
    assert seg.motion_resegment(skip={0}) == [] and seg.n_states == 1
    seg.max_states = 1
    assert seg.motion_resegment(skip=set()) == []


def _brute_force_accuracy(points, positive):
    best = -1.0
    for axis in range(points.shape[1]):
        for threshold in np.unique(points[:, axis])[:-1]:
            above = points[:, axis] > threshold
            right = max(np.mean(above == positive), np.mean(above != positive))
            best = max(best, right)
    return best


@settings(max_examples=50, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(2, 30), dim=st.integers(1, 3))
def test_the_sign_cut_is_the_best_axis_threshold(seed, n, dim):
    rng = np.random.default_rng(seed)
    points = rng.integers(0, 4, size=(n, dim)).astype(float)  # ties on purpose
    positive = rng.random(n) < 0.5
    cut = best_sign_cut(points, positive)
    best = _brute_force_accuracy(points, positive)
    if cut is None:
        assert best == -1.0
    else:
        assert cut.accuracy == pytest.approx(best)
        above = cut.beyond(points)
        assert above.any() and not above.all()
        assert max(np.mean(above == positive), np.mean(above != positive)) == pytest.approx(cut.accuracy)

"""The tie split: two primitives' fitted returns tie along a hyperplane (docs/research-log.md F53)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats

from issrl.segmentation.datastore import DataStore
from issrl.segmentation.segmentation import TIE_VISITS, Segmentation
from issrl.segmentation.tie import fit_tie

X = np.array([0.0, 0.5, 1.0, 1.5, 2.0])
R = np.array([1.0, -2.0, 0.0, 2.0, -1.0])  # orthogonal to 1 and to X: the lines fit exactly


def test_the_tie_of_two_crossing_lines_by_hand():
    # a's returns x + 0.1 r, b's 2 - x + 0.1 r: the fits are slope 1, level 0 and slope -1, level 2,
    # so a's less b's is 2x - 2, tied at x = 1. Separate lines leave 2 x 0.01 x 10 = 0.2; one shared
    # slope (0, by symmetry) with a level each (1 and 1) leaves 2 x (2.5 + 0.1) = 5.2, so
    # F = (5.2 - 0.2) / 1 / (0.2 / (10 - 4)) = 150 on (1, 6) degrees of freedom.
    ones = np.ones(5)
    tie = fit_tie((X[:, None], X + 0.1 * R, ones), (X[:, None], 2.0 - X + 0.1 * R, ones))
    assert tie is not None
    assert tie.direction == pytest.approx([2.0]) and tie.offset == pytest.approx(-2.0)
    assert tie.p == pytest.approx(stats.f.sf(150.0, 1, 6))
    assert tie.beyond(np.array([[0.9], [1.1]])).tolist() == [False, True]


def test_parallel_lines_or_too_few_data_make_no_tie():
    ones = np.ones(5)
    parallel = fit_tie((X[:, None], X + 0.1 * R, ones), (X[:, None], X + 1.0 + 0.1 * R, ones))
    assert parallel is not None and parallel.p > 0.5, "the same slope, another level: no tie to trust"
    few = fit_tie((X[:2, None], X[:2], ones[:2]), (X[:2, None], X[:2], ones[:2]))
    assert few is None, "4 data, 4 coefficients: no degrees of freedom"


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000))
def test_swapping_the_primitives_turns_the_tie_around(seed):
    rng = np.random.default_rng(seed)
    a = (rng.normal(size=(12, 2)), rng.normal(size=12), rng.integers(1, 5, 12))
    b = (rng.normal(size=(9, 2)), rng.normal(size=9), rng.integers(1, 5, 9))
    ab, ba = fit_tie(a, b), fit_tie(b, a)
    assert ab is not None and ba is not None
    assert ab.p == pytest.approx(ba.p, rel=1e-6, abs=1e-12)
    assert ab.direction == pytest.approx(-ba.direction) and ab.offset == pytest.approx(-ba.offset)
    points = rng.normal(size=(20, 2))
    off_tie = np.abs(points @ ab.direction + ab.offset) > 1e-9
    assert (ab.beyond(points) != ba.beyond(points))[off_tie].all()


def _crossing() -> Segmentation:
    """One state of 1-D data on [0, 2], primitive 0's step returns rising with x and primitive 1's
    falling, tied at x = 1; every datum visited once."""
    store = DataStore(np.ones(1), 2, eps=1e-9, beta=0.5, max_data=10_000)
    seg = Segmentation(store, variance_threshold=1.0, prediction_threshold=9.0, min_model_data=3, min_region_data=5,
                       min_outcome_support=3, min_goal_share_gap=0.3, max_states=10, rng=np.random.default_rng(0),
                       split_by=("tie",), fit_models=False)
    n = TIE_VISITS * 2 + 10  # past the visits the test needs per primitive (dim + 1 = 2 coefficients)
    xs = np.linspace(0.0, 2.0, n)
    wobble = 0.05 * np.sin(np.arange(n) * 1.7)
    for m, line in ((0, 5.0 + xs), (1, 7.0 - xs)):
        indices = [seg.add(m, np.array([x]), np.array([0.0]))[0] for x in xs]
        store.record_step_returns(np.array(indices), line + wobble)
    return seg


def test_a_state_is_cut_where_its_primitives_returns_tie_and_the_cut_binds():
    seg = _crossing()
    assert seg.tie_unready() == set()
    splits = seg.tie_resegment(skip=set())
    assert [split.policy for split in splits] == ["T"] and seg.n_states == 2
    below = seg.classify(np.array([0.9]))
    assert seg.classify(np.array([1.1])) != below
    # The cut binds beyond the data: far past them a place is still on its side of x = 1.
    assert seg.classify(np.array([-50.0])) == below and seg.classify(np.array([50.0])) != below
    assert seg.tie_directions().shape == (1, 1) and abs(seg.tie_directions()[0, 0]) == pytest.approx(1.0)
    assert seg.tie_resegment(skip=set()) == [], "tested again only once the support grew by half"


def test_the_tie_cut_survives_a_save_and_a_new_norm():
    seg = _crossing()
    seg.tie_resegment(skip=set())
    arrays, values = seg.state_arrays()
    store = DataStore.from_arrays(seg.store.arrays(), np.ones(1), 2, 1e-9, 0.5, 10_000)
    again = Segmentation(store, variance_threshold=1.0, prediction_threshold=9.0, min_model_data=3, min_region_data=5,
                         min_outcome_support=3, min_goal_share_gap=0.3, max_states=10, rng=np.random.default_rng(0),
                         split_by=("tie",), fit_models=False)
    again.restore(arrays, values)
    points = np.linspace(-3.0, 5.0, 41)[:, None]
    assert again.classify_many(points).tolist() == seg.classify_many(points).tolist()
    seg.reweigh(np.array([4.0]))  # the same places, measured in a norm four times as long
    assert seg.classify_many(points).tolist() == again.classify_many(points).tolist()

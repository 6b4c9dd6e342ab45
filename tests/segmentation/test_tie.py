"""The tie split: two primitives' fitted returns tie along a hyperplane (docs/research-log.md F53)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats

from issrl.segmentation.datastore import DataStore
from issrl.segmentation.segmentation import TIE_VISITS, Segmentation
from issrl.segmentation.tie import features_that_differ, fit_lines, fit_tie, manly_lambda, manly_transform

X = np.array([0.0, 0.5, 1.0, 1.5, 2.0])
R = np.array([1.0, -2.0, 0.0, 2.0, -1.0])  # orthogonal to 1 and to X: the lines fit exactly


def test_the_tie_of_two_crossing_lines_by_hand():
    # a's returns x + 0.1 r, b's 2 - x + 0.1 r: the fits are slope 1, level 0 and slope -1, level 2,
    # so a's less b's is 2x - 2, tied at x = 1. Separate lines leave 2 x 0.01 x 10 = 0.2; one shared
    # slope (0, by symmetry) with a level each (1 and 1) leaves 2 x (2.5 + 0.1) = 5.2, so
    # F = (5.2 - 0.2) / 1 / (0.2 / (10 - 4)) = 150 on (1, 6) degrees of freedom.
    ones = np.ones(5)
    tie = fit_tie((X[:, None], X + 0.1 * R, ones), (X[:, None], 2.0 - X + 0.1 * R, ones), 0.01)
    assert tie is not None
    assert tie.direction == pytest.approx([2.0]) and tie.offset == pytest.approx(-2.0)
    assert tie.p == pytest.approx(stats.f.sf(150.0, 1, 6))
    assert tie.beyond(np.array([[0.9], [1.1]])).tolist() == [False, True]


def test_parallel_lines_or_too_few_data_make_no_tie():
    ones = np.ones(5)
    a, b = (X[:, None], X + 0.1 * R, ones), (X[:, None], X + 1.0 + 0.1 * R, ones)
    parallel = fit_tie(a, b, 1.0)
    assert parallel is not None and parallel.p > 0.5, "the same slope, another level: no tie to trust"
    assert fit_tie(a, b, 0.01) is None, "no feature whose slopes differ"
    few = fit_tie((X[:2, None], X[:2], ones[:2]), (X[:2, None], X[:2], ones[:2]), 1.0)
    assert few is None, "4 data, 4 coefficients: no degrees of freedom"


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000))
def test_swapping_the_primitives_turns_the_tie_around(seed):
    rng = np.random.default_rng(seed)
    a = (rng.normal(size=(12, 2)), rng.normal(size=12), rng.integers(1, 5, 12))
    b = (rng.normal(size=(9, 2)), rng.normal(size=9), rng.integers(1, 5, 9))
    ab, ba = fit_tie(a, b, 1.0), fit_tie(b, a, 1.0)
    assert ab is not None and ba is not None
    assert ab.p == pytest.approx(ba.p, rel=1e-6, abs=1e-12)
    assert ab.direction == pytest.approx(-ba.direction) and ab.offset == pytest.approx(-ba.offset)
    points = rng.normal(size=(20, 2))
    off_tie = np.abs(points @ ab.direction + ab.offset) > 1e-9
    assert (ab.beyond(points) != ba.beyond(points))[off_tie].all()


def test_returns_that_fall_with_a_logarithm_tie_where_their_lines_do():
    # a's returns -log(3 - x), b's -log(3 - (1.5 - 0.5 x)): both increasing in a line that ties
    # with the other's at x = 1. Manly's transform at lam = -1 makes them those lines exactly, so
    # the chosen lam is near -1 and the tie near 1; lines through the returns themselves cross
    # at 0.95.
    x = np.linspace(0.0, 2.0, 21)
    ones = np.ones(21)
    a = (x[:, None], -np.log(3.0 - x), ones)
    b = (x[:, None], -np.log(3.0 - (1.5 - 0.5 * x)), ones)
    assert manly_lambda(a, b) == pytest.approx(-1.0, abs=0.05)
    tie = fit_tie(a, b, 0.01)
    assert tie is not None
    assert -tie.offset / tie.direction[0] == pytest.approx(1.0, abs=0.002)
    plain = np.polyfit(x, a[1], 1) - np.polyfit(x, b[1], 1)
    assert -plain[1] / plain[0] == pytest.approx(0.951, abs=0.001)


def test_a_feature_whose_slopes_are_the_same_leaves_the_direction():
    # a's returns x + 0.5 z, b's 2 - x + 0.5 z, with a wobble: z's two slopes are the same, so z is
    # dropped and the lines refitted on x alone (z is orthogonal to x here): a's less b's 2x - 2.
    x = np.linspace(0.0, 2.0, 9)
    z = np.array([1.0, -1.0, 1.0, -1.0, 0.0, 1.0, -1.0, 1.0, -1.0])
    wobble = 0.01 * np.array([1.0, 1.0, -1.0, -1.0, 0.0, -1.0, -1.0, 1.0, 1.0])
    points, ones = np.column_stack([x, z]), np.ones(9)
    a, b = (points, x + 0.5 * z + wobble, ones), (points, 2.0 - x + 0.5 * z - wobble, ones)
    tie = fit_tie(a, b, 0.01)
    assert tie is not None
    assert tie.direction[1] == 0.0
    assert tie.direction[0] == pytest.approx(2.0, rel=0.01) and tie.offset == pytest.approx(-2.0, rel=0.01)


def test_of_two_features_that_move_together_the_tie_keeps_the_one_the_returns_follow():
    # a's returns x + noise, b's 2 - x + noise, with v = x + noise beside x: on v alone the lines
    # leave 17 % more residual than on x alone, though in the fit on both v's two slopes differ
    # the more significantly (backward elimination kept v; research-log F58). Forward selection
    # takes x, and v adds nothing significant to it.
    rng = np.random.default_rng(1993)
    sides = []
    for sign, level in ((1.0, 0.0), (-1.0, 2.0)):
        x = rng.uniform(0.0, 2.0, 20)
        v = x + 0.2 * rng.standard_normal(20)
        sides.append((np.column_stack([x, v]), level + sign * x + 0.3 * rng.standard_normal(20), np.ones(20)))
    alone = [fit_lines(tuple(sides), [f])[1] for f in (0, 1)]
    assert alone[1] > 1.15 * alone[0]
    tie = fit_tie(sides[0], sides[1], 0.01)
    assert tie is not None
    assert tie.direction[1] == 0.0 and tie.direction[0] == pytest.approx(2.0, rel=0.2)
    assert -tie.offset / tie.direction[0] == pytest.approx(1.0, abs=0.1)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000))
def test_the_first_feature_kept_leaves_the_least_residual_alone(seed):
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(30, 3))
    weights = rng.normal(size=3)
    a = (points[:15], points[:15] @ weights + 0.3 * rng.normal(size=15), rng.integers(1, 5, 15))
    b = (points[15:], -(points[15:] @ weights) + 0.3 * rng.normal(size=15), rng.integers(1, 5, 15))
    features, _ = features_that_differ((a, b), 1.0)
    assert sorted(features) == [0, 1, 2], "at level 1 every feature is kept"
    residuals = [fit_lines((a, b), [f])[1] for f in range(3)]
    assert residuals[features[0]] == pytest.approx(min(residuals))


def test_linear_returns_are_left_as_they_are():
    assert manly_lambda((X[:, None], X + 0.1 * R, np.ones(5)), (X[:, None], 2.0 - X + 0.1 * R, np.ones(5))) == 0.0
    assert manly_lambda((X[:, None], np.ones(5), np.ones(5)), (X[:, None], np.ones(5), np.ones(5))) == 0.0


@settings(max_examples=40, deadline=None)
@given(st.floats(-1e3, 1e3), st.floats(1e-3, 1e3))
def test_the_transform_rises_with_the_return(centre, scale):
    returns = np.linspace(-3.0, 3.0, 13) * scale + centre
    for lam in (-1.0 / scale, 0.0, 1.0 / scale):
        assert np.all(np.diff(manly_transform(returns, lam, centre)) > 0)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000), st.integers(-3, 3), st.floats(-100.0, 100.0))
def test_the_tie_does_not_depend_on_the_returns_units_or_level(seed, power, shift):
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(30, 2))
    a = (x[:15], np.exp(x[:15] @ [0.5, -0.3]) + 0.1 * rng.normal(size=15), rng.integers(1, 5, 15))
    b = (x[15:], np.exp(x[15:] @ [-0.2, 0.4]) + 0.1 * rng.normal(size=15), rng.integers(1, 5, 15))
    moved = [(p, y * 2.0 ** power + shift, v) for p, y, v in (a, b)]
    one, other = fit_tie(a, b, 1.0), fit_tie(*moved, 1.0)
    assert one is not None and other is not None
    assert one.p == pytest.approx(other.p, rel=1e-6, abs=1e-12)
    length, other_length = np.linalg.norm(one.direction), np.linalg.norm(other.direction)
    assert one.direction / length == pytest.approx(other.direction / other_length, abs=1e-6)
    assert one.offset / length == pytest.approx(other.offset / other_length, abs=1e-6)


def _one_state() -> Segmentation:
    store = DataStore(np.ones(1), 2, eps=1e-9, beta=0.5, max_data=10_000)
    return Segmentation(store, variance_threshold=1.0, prediction_threshold=9.0, min_model_data=3, min_region_data=5,
                        min_outcome_support=3, min_goal_share_gap=0.3, max_states=10, rng=np.random.default_rng(0),
                        split_by=("tie",), fit_models=False)


def _crossing() -> Segmentation:
    """One state of 1-D data on [0, 2], primitive 0's step returns rising with x and primitive 1's
    falling, tied at x = 1; every datum visited once."""
    seg = _one_state()
    store = seg.store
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


def test_the_visits_a_tie_s_test_lacks_are_counted_per_primitive_by_hand():
    seg = _one_state()
    store = seg.store
    first = [seg.add(0, np.array([x]), np.array([0.0]))[0] for x in np.linspace(0.0, 1.0, 130)]
    second = [seg.add(1, np.array([x]), np.array([0.0]))[0] for x in np.linspace(2.0, 3.0, 25)]
    store.record_step_returns(np.array(first), np.ones(130))
    store.record_step_returns(np.array(second[:20] * 2), np.ones(40))  # 20 data visited twice, 5 never
    # The test needs TIE_VISITS x (dim + 1) = 120 visits of each: primitive 0 has 130, primitive 1 has 40.
    assert TIE_VISITS == 60
    assert seg.tie_shortfall(0).tolist() == [0.0, 80.0]
    assert seg.tie_unready() == {0}


def _partial(second: np.ndarray, returns_of_second, n: int = 20) -> Segmentation:
    """One state short of the tie test's visits: primitive 0's n data on [0, 2], its step returns
    5 + x, and primitive 1's at `second` with `returns_of_second` of them, each visited once."""
    seg = _one_state()
    wobble = lambda k: 0.05 * np.sin(np.arange(k) * 1.7)  # noqa: E731
    xs = np.linspace(0.0, 2.0, n)
    indices = [seg.add(0, np.array([x]), np.array([0.0]))[0] for x in xs]
    seg.store.record_step_returns(np.array(indices), 5.0 + xs + wobble(n))
    indices = [seg.add(1, np.array([x]), np.array([0.0]))[0] for x in second]
    seg.store.record_step_returns(np.array(indices), returns_of_second(second) + wobble(len(second)))
    return seg


def _short(seg: Segmentation) -> bool:
    """Whether each primitive still lacks visits for the tie's test (the record is partial)."""
    return bool((seg.tie_shortfall(0) > 0).all())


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


def test_a_tie_is_in_sight_where_the_partial_record_s_lines_cross_inside_the_data_by_hand():
    xs = np.linspace(0.0, 2.0, 20)
    crossing = _partial(xs, lambda x: 7.0 - x)  # tied at x = 1, ten data on each side
    assert _short(crossing) and crossing.tie_in_sight(0)
    # A pit: the other primitive's returns are below everywhere (they would tie at x = -4.5).
    below = _partial(xs, lambda x: 0.5 - 0.1 * x)
    assert _short(below) and not below.tie_in_sight(0)
    # Slopes that differ, tied at x = 1.9: beyond it, too few data for a state (min_region_data 5).
    edge = _partial(xs, lambda x: np.full_like(x, 6.9))
    assert not edge.tie_in_sight(0)
    # Primitive 1 with two visits, no more than a line's two coefficients: nothing to fit.
    assert not _partial(np.array([0.5, 1.5]), lambda x: 7.0 - x).tie_in_sight(0)
    # With the test's visits there is nothing to make up: the test itself decides.
    assert not _crossing().tie_in_sight(0)



"""The motion split (beyond the paper): cut a state where a sensor output's motion reverses, or where a
primitive's motion of it stops."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from issrl.segmentation.datastore import DataStore
from issrl.segmentation.motion import MIN_ACCURACY, AxisCut, CutSide, best_axis_cut, best_motion_cut, mixed, moving
from issrl.segmentation.segmentation import Segmentation


def _motion_only(store, rng=None):
    """A segmentation over `store` that splits by the motion split alone (halves of 5 data or more)."""
    return Segmentation(store, variance_threshold=1e-4, prediction_threshold=9e-4, min_model_data=4, min_region_data=5,
                        min_outcome_support=3, min_goal_share_gap=0.3, max_states=50,
                        rng=np.random.default_rng(0) if rng is None else rng, split_by=("motion",), fit_models=False)


def _motion_segmentation(rates, grid=8, n_primitives=1):
    """Primitives over a grid x0, x1 in [-1, 1] (grid x grid data each) with sdot = rates(x, primitive)."""
    seg = _motion_only(DataStore(np.ones(2), n_primitives, eps=1e-6, beta=0.5, max_data=100_000))
    points = [np.array([a, b]) for a in np.linspace(-1.0, 1.0, grid) for b in np.linspace(-0.95, 0.95, grid)]
    for m in range(n_primitives):
        for s in points:
            seg.add(m, s + 1e-3 * m, rates(s) if n_primitives == 1 else rates(s, m))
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


def test_rates_too_small_to_be_told_from_noise_count_as_still():
    # The second output rises at 1 where x1 > -0.5 and falls where x1 < -0.5 (a quarter of the
    # data): a reversal, cut along x1. Falling at 0.001, under a tenth of the median |rate| (1), it
    # does not move: no reversal, but the primitive stops moving it there, and the stop cuts at the
    # same place. Rates of 0.001 of either sign at random places, beside rates of 1, cut nowhere.
    for fall in (-1.0, -0.001):
        seg, points = _motion_segmentation(lambda s, fall=fall: np.array([1.0, 1.0 if s[1] > -0.5 else fall]))
        assert [split.policy for split in seg.motion_resegment(skip=set())] == ["M"]
        falling = seg.classify(np.array([0.0, -0.9]))
        assert all((seg.classify(s) == falling) == bool(s[1] < -0.5) for s in points)
    rng = np.random.default_rng(1)
    seg, _ = _motion_segmentation(lambda s: np.array([1.0, rng.choice([1.0, 1e-3, -1e-3])]))
    assert seg.motion_resegment(skip=set()) == []


def test_a_primitive_s_stop_at_a_wall_is_cut_by_hand():
    # The point task's wall: the primitive moves x0 at 0.05 until x0 = 0.5 and not beyond. The
    # grid's x0 values are -1, -0.714, ..., 0.429, 0.714, 1: the two columns beyond the wall (a
    # quarter of the data, at least MIN_MINORITY) are still, and the cut falls midway between
    # 0.429 and 0.714.
    x = np.array([[a, b] for a in np.linspace(-1.0, 1.0, 8) for b in np.linspace(-0.95, 0.95, 8)])
    sdot = np.stack([np.where(x[:, 0] < 0.5, 0.05, 0.0), np.zeros(len(x))], axis=1)
    cut = best_motion_cut(x, sdot, np.zeros(len(x), dtype=int), 1, np.median(np.abs(sdot), axis=0), least=10)
    assert cut.axis == 0 and cut.threshold == pytest.approx((3 / 7 + 5 / 7) / 2) and cut.accuracy == 1.0


def test_opposite_primitives_and_primitive_dependent_reversals_are_not_cut():
    # Two primitives move x0 opposite ways everywhere (the point task's +x and -x): the pooled
    # signs are mixed, but no threshold tells them apart.
    seg, _ = _motion_segmentation(lambda s, m: np.array([1.0 if m == 0 else -1.0, 0.5]), n_primitives=2)
    assert seg.motion_resegment(skip=set()) == []
    # Each primitive reverses x0's rate at its own place (MountainCar's v' along x, where the push
    # outweighs the slope): primitive 0 at x0 = -0.5, primitive 1 at x0 = 0.5. Each alone would be
    # cut at 100 %; pooled, the middle half of the grid rises under one and falls under the
    # other, and the best threshold gives 3/4 of the signs, under MIN_ACCURACY.
    seg, _ = _motion_segmentation(lambda s, m: np.array([1.0 if s[0] > (-0.5 if m == 0 else 0.5) else -1.0, 0.5]),
                                  n_primitives=2)
    assert seg.motion_resegment(skip=set()) == []
    one, _ = _motion_segmentation(lambda s: np.array([1.0 if s[0] > -0.5 else -1.0, 0.5]))
    assert len(one.motion_resegment(skip=set())) == 1


def test_skipped_states_and_the_state_cap_are_respected():
    seg, _ = _motion_segmentation(lambda s: np.array([s[1], -0.1]))
    assert seg.motion_resegment(skip={0}) == [] and seg.n_states == 1
    seg.max_states = 1
    assert seg.motion_resegment(skip=set()) == []


def _axis_cut_by_hand(points, labels):
    """Every threshold midway between two distinct neighbouring values of every axis, scored one
    by one; of equals, the lowest axis and threshold (as `best_axis_cut` states)."""
    best = None
    for axis in range(points.shape[1]):
        values = np.unique(points[:, axis])
        for low, high in zip(values[:-1], values[1:]):
            above = points[:, axis] > low
            right = max(np.mean(above == labels), np.mean(above != labels))
            if best is None or right > best.accuracy + 1e-12:
                best = AxisCut(axis, 0.5 * (low + high), right)
    return best


@settings(max_examples=50, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(2, 30), dim=st.integers(1, 3))
def test_the_axis_cut_is_the_best_axis_threshold(seed, n, dim):
    rng = np.random.default_rng(seed)
    points = rng.integers(0, 4, size=(n, dim)).astype(float)  # ties on purpose
    positive = rng.random(n) < 0.5
    cut = best_axis_cut(points, positive)
    by_hand = _axis_cut_by_hand(points, positive)
    best = -1.0 if by_hand is None else by_hand.accuracy
    if cut is None:
        assert best == -1.0
    else:
        assert cut.accuracy == pytest.approx(best)
        above = cut.beyond(points)
        assert above.any() and not above.all()
        assert max(np.mean(above == positive), np.mean(above != positive)) == pytest.approx(cut.accuracy)


def _motion_cut_by_hand(points, sdot, primitives, n_primitives, scale, least):
    """`best_motion_cut` as its docstring reads, each candidate's data scored afresh."""
    best = None
    for i in range(points.shape[1]):
        moved = moving(sdot[:, i], float(scale[i]))
        candidates = []
        if moved.sum() >= least and mixed(sdot[moved, i] > 0):
            candidates.append(_axis_cut_by_hand(points[moved], sdot[moved, i] > 0))
        for m in range(n_primitives):
            of_m = primitives == m
            if of_m.sum() >= least and mixed(moved[of_m]):
                candidates.append(_axis_cut_by_hand(points[of_m], moved[of_m]))
        for cut in candidates:
            passes = cut is not None and cut.accuracy >= MIN_ACCURACY - 1e-12
            if passes and (best is None or cut.accuracy > best.accuracy + 1e-12):
                best = cut
    return best


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(4, 60), dim=st.integers(1, 3), n_primitives=st.integers(1, 3))
def test_the_motion_cut_is_the_best_cut_of_each_candidate_s_own_data(seed, n, dim, n_primitives):
    # best_motion_cut sorts each axis once and filters that order for every candidate; the cut
    # must be the one found by scoring every threshold of each candidate's own data by hand.
    # Rates that reverse or stop at a random threshold, with noise, so that some candidates pass
    # MIN_ACCURACY (286 of 300 seeds give a cut); coarse coordinates, so that projections tie.
    rng = np.random.default_rng(seed)
    points = np.round(rng.uniform(-1.0, 1.0, size=(n, dim)), 1)
    primitives = rng.integers(0, n_primitives, size=n)
    edge = rng.uniform(-0.5, 0.5, size=dim)
    sdot = np.where(points > edge, 1.0, rng.choice([-1.0, 0.0], size=dim)) * (rng.random((n, dim)) > 0.05)
    scale = np.median(np.abs(sdot), axis=0) + 1e-9
    least = int(rng.integers(2, 8))
    cut = best_motion_cut(points, sdot, primitives, n_primitives, scale, least)
    by_hand = _motion_cut_by_hand(points, sdot, primitives, n_primitives, scale, least)
    assert (cut is None) == (by_hand is None)
    if cut is not None:
        assert (cut.axis, cut.threshold, cut.accuracy) == pytest.approx((by_hand.axis, by_hand.threshold, by_hand.accuracy))


def test_a_motion_cut_binds_places_far_from_the_data_that_made_it():
    # Data in two blocks: on the left (x0 in [-1, -0.5]) the first output's rate x1 takes both
    # signs; on the right (x0 in [0.5, 1]) only x1 < 0 was seen. The motion split cuts along x1
    # between the rates' signs, near 0. The right block's point (1, 0.5), never seen, is nearest
    # to the right block's data (below the cut, 0.64 away, against 1.5 to the left block's):
    # by the nearest datum alone it would fall below the cut. The cut binds: it is above.
    seg = _motion_only(DataStore(np.ones(2), 1, eps=1e-6, beta=0.5, max_data=10_000))
    left = [np.array([a, b]) for a in np.linspace(-1.0, -0.5, 6) for b in np.linspace(-0.95, 0.95, 8)]
    right = [np.array([a, b]) for a in np.linspace(0.5, 1.0, 6) for b in np.linspace(-0.95, 0.95, 8)[:4]]
    for s in left + right:
        seg.add(0, s, np.array([s[1], -0.1]))
    [split] = seg.motion_resegment(skip=set())
    [side] = seg.cut_sides(split.child)
    assert side.axis == 1 and side.beyond and side.threshold == pytest.approx(0.0, abs=1e-12)  # midway, -0.1357 and 0.1357
    assert seg.cut_sides(split.parent) == (CutSide(1, side.threshold, False),)
    above, below = seg.classify(np.array([-0.75, 0.5])), seg.classify(np.array([1.0, -0.5]))
    assert above == split.child and below == split.parent
    assert seg.classify(np.array([1.0, 0.5])) == above
    assert seg.classify_many(np.array([[1.0, 0.5], [1.0, -0.5], [3.0, 0.01]])).tolist() == [above, below, above]
    # A later datum there is stored in the state the cut gives.
    index, state = seg.add(0, np.array([1.0, 0.5]), np.array([0.5, -0.1]))
    assert state == above


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_every_place_falls_in_a_state_whose_cut_sides_it_is_on(seed):
    # sdot = (x1, x0): the first cut is along x1, each half is cut along x0 next. The data leave
    # most of one quadrant unvisited, so that places there are nearest to data across a cut; the
    # places asked about reach far outside the data.
    rng = np.random.default_rng(seed)
    seg = _motion_only(DataStore(np.ones(2), 1, eps=1e-6, beta=0.5, max_data=10_000), rng)
    for s in rng.uniform(-1.0, 1.0, size=(300, 2)):
        if min(s) < 0 or rng.random() < 0.05:
            seg.add(0, s, np.array([s[1], s[0]]))
    for _ in range(3):
        seg.motion_resegment(skip=set())
    assert seg.n_states >= 3
    points = rng.uniform(-3.0, 3.0, size=(60, 2))
    states = seg.classify_many(points)
    assert states.tolist() == [seg.classify(p) for p in points]
    for p, state in zip(points, states):
        assert all(side.holds(seg.store.scaled(p)[None, :])[0] for side in seg.cut_sides(int(state)))


def test_the_cut_sides_are_saved_and_restored_as_plain_data():
    import json

    seg, _ = _motion_segmentation(lambda s: np.array([s[1], s[0]]))
    for _ in range(2):
        seg.motion_resegment(skip=set())
    arrays, values = seg.state_arrays()
    values = json.loads(json.dumps(values))
    again = _motion_only(seg.store)
    again.restore(arrays, values)
    assert [again.cut_sides(k) for k in range(again.n_states)] == [seg.cut_sides(k) for k in range(seg.n_states)]
    assert any(seg.cut_sides(k) for k in range(seg.n_states))
    far = np.random.default_rng(0).uniform(-3.0, 3.0, size=(50, 2))
    assert again.classify_many(far).tolist() == seg.classify_many(far).tolist()
    with pytest.raises(ValueError, match="cut sides for 1 states"):
        again.restore(arrays, {**values, "cut_sides": [[]]})

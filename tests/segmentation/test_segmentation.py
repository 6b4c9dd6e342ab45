"""Section 4.2: splitting by prediction (policy A) and by reward (policy B), NN classification."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from issrl.segmentation.datastore import DataStore
from issrl.segmentation.segmentation import Segmentation


def segmentation(
    dim=1, n_primitives=1, variance_threshold=1e-4, min_region_data=5, seed=0, eps=1e-6, split_by=("prediction", "reward"),
    reward_split_p=None,
) -> Segmentation:
    store = DataStore(np.ones(dim), n_primitives, eps=eps, beta=0.5, max_data=100_000)
    return Segmentation(
        store,
        variance_threshold=variance_threshold,
        prediction_threshold=9 * variance_threshold,
        min_model_data=dim + 2,
        min_region_data=min_region_data,
        min_outcome_support=3,
        min_goal_share_gap=0.3,
        max_states=50,
        rng=np.random.default_rng(seed),
        split_by=split_by,
        reward_split_p=reward_split_p,
    )


def test_fig2_piecewise_linear_field_splits_into_its_two_pieces():
    # The paper's Fig. 2 in one dimension: sdot = s left of 0.5, sdot = 1 - s right of it.
    seg = segmentation()
    s = np.linspace(0.0, 1.0, 40)
    for x in s:
        seg.add(0, np.array([x]), np.array([x if x < 0.5 else 1.0 - x]))
    splits = []
    while True:
        new = seg.resegment()
        if not new:
            break
        splits += new
    assert seg.n_states == 2 and len(splits) == 1 and splits[0].policy == "A"
    left, right = seg.labels[:20], seg.labels[20:40]
    assert len(set(left)) == 1 and len(set(right)) == 1 and left[0] != right[0]
    for state in (0, 1):
        assert seg.model(state, 0).residual_variance < 1e-20, "each piece is linear: splitting settles"


def test_without_the_prediction_policy_fig2_fits_models_but_does_not_split():
    seg = segmentation(split_by=("reward",))
    for x in np.linspace(0.0, 1.0, 40):
        seg.add(0, np.array([x]), np.array([x if x < 0.5 else 1.0 - x]))
    assert seg.resegment() == [] and seg.n_states == 1
    # The one state's model is the least-squares line through the tent: a misfit, kept for eq. 2.
    assert seg.model(0, 0) is not None and seg.model(0, 0).residual_variance > 1e-3


def _rare_goals_right_of_half(seg):
    # 40 data on a line, a linear field. Right of 0.5 four data (well inside) led to the goal twice, the
    # others there 8 times elsewhere; left of it every datum 10 times elsewhere. Goal shares: right
    # 8 / 136 = 0.06, left 0 / 200: a gap of 0.06, below the 0.3 the share test asks for, while
    # Fisher's exact test on [[0, 200], [8, 128]] gives p = 0.0006.
    for k, x in enumerate(np.linspace(0.0, 1.0, 40)):
        index, _ = seg.add(0, np.array([x]), np.array([1.0]))
        goal_datum = x > 0.6 and k % 4 == 1
        for _ in range(2 if goal_datum else (8 if x > 0.5 else 10)):
            seg.store.record_outcome(np.array([index]), reached_goal=goal_datum)
    return seg.reward_resegment()


def test_rare_goals_split_by_fisher_test_but_not_by_the_share_gap():
    assert _rare_goals_right_of_half(segmentation()) == []
    seg = segmentation(reward_split_p=0.01)
    assert [split.policy for split in _rare_goals_right_of_half(seg)] == ["B"]
    assert seg.classify(np.array([0.9])) != seg.classify(np.array([0.1]))
    # At a stricter level than the p-value the split is refused.
    assert _rare_goals_right_of_half(segmentation(reward_split_p=1e-4)) == []


def _returns_on_a_line(seg, right_return, left_return=-1.0, noise=0.0):
    rng = np.random.default_rng(0)
    for x in np.linspace(0.0, 1.0, 40):
        index, _ = seg.add(0, np.array([x]), np.array([1.0]))
        for _ in range(3):
            value = (right_return if x > 0.5 else left_return) + noise * rng.standard_normal()
            seg.store.record_return(np.array([index]), value)
    return seg.value_resegment()


def test_the_value_split_separates_where_returns_differ():
    # One primitive, a linear field (no policy A split), no goal: returns -1 left of 0.5, +0.5 right.
    seg = segmentation(split_by=("value",))
    assert [split.policy for split in _returns_on_a_line(seg, right_return=0.5, noise=0.1)] == ["V"]
    right = seg.labels[:40][np.linspace(0.0, 1.0, 40) > 0.5]
    assert len(set(right)) == 1 and seg.classify(np.array([0.9])) != seg.classify(np.array([0.1]))
    # Mean returns per datum: 20 near -1 against 20 near 0.5, the KS statistic 1.
    assert np.allclose(seg.store.return_count[:40], 3)


def test_the_value_split_leaves_equal_returns_alone():
    assert _returns_on_a_line(segmentation(split_by=("value",)), right_return=-1.0, noise=0.1) == []
    # And without the value policy, differing returns split nothing.
    assert _returns_on_a_line(segmentation(split_by=("prediction", "reward")), right_return=0.5, noise=0.1) == []


def _two_primitives_on_a_line(seg, left, right):
    # 40 points on a line, each observed with both primitives (linear fields); every datum gets
    # three returns near `left[m]` or `right[m]` for its primitive m.
    rng = np.random.default_rng(0)
    for x in np.linspace(0.0, 1.0, 40):
        for m in (0, 1):
            index, _ = seg.add(m, np.array([x]), np.array([1.0 - 2 * m]))
            for _ in range(3):
                seg.store.record_return(np.array([index]), (right if x > 0.5 else left)[m] + 0.05 * rng.standard_normal())
    return seg.value_resegment()


def test_the_action_split_needs_the_halves_to_prefer_different_primitives():
    # Right of 0.5 primitive 1 is best, left of it primitive 0: the action split divides there.
    seg = segmentation(n_primitives=2, split_by=("action",))
    assert len(_two_primitives_on_a_line(seg, left=(0.5, -1.0), right=(-1.0, 0.5))) == 1
    assert seg.classify(np.array([0.9])) != seg.classify(np.array([0.1]))
    # Values that differ between the halves while primitive 0 stays best everywhere: the value
    # split divides, the action split does not.
    values = segmentation(n_primitives=2, split_by=("value",))
    assert len(_two_primitives_on_a_line(values, left=(0.5, -1.0), right=(0.9, 0.2))) == 1
    actions = segmentation(n_primitives=2, split_by=("action",))
    assert _two_primitives_on_a_line(actions, left=(0.5, -1.0), right=(0.9, 0.2)) == []


def test_without_the_reward_policy_outcomes_do_not_split():
    seg = segmentation(split_by=("prediction",))
    for x in np.linspace(0.0, 1.0, 40):
        index, _ = seg.add(0, np.array([x]), np.array([1.0]))
        seg.store.record_outcome(np.array([index]), reached_goal=x > 0.5)
    assert seg.reward_resegment() == [] and seg.n_states == 1


def test_unknown_split_policies_are_named():
    with pytest.raises(ValueError, match="unknown policies \\['values'\\]"):
        segmentation(split_by=("prediction", "values"))


def test_classify_many_agrees_with_classify():
    seg = segmentation()
    for x in np.linspace(0.0, 1.0, 40):
        seg.add(0, np.array([x]), np.array([x if x < 0.5 else 1.0 - x]))
    seg.resegment()
    probes = np.random.default_rng(1).uniform(-0.2, 1.2, size=(200, 1))
    assert seg.classify_many(probes).tolist() == [seg.classify(p) for p in probes]


def test_a_linear_field_never_splits():
    seg = segmentation()
    for x in np.linspace(0.0, 1.0, 40):
        seg.add(0, np.array([x]), np.array([3 * x - 1]))
    assert seg.resegment() == [] and seg.n_states == 1


def test_min_region_data_stops_splitting():
    seg = segmentation(min_region_data=15)
    for x in np.linspace(0.0, 1.0, 20):
        seg.add(0, np.array([x]), np.array([abs(x - 0.5)]))
    assert seg.resegment() == []


def test_reward_split_separates_goal_leading_data():
    # One primitive, a linear field (no policy A split), but the data right of 0.5 led to the goal.
    seg = segmentation()
    for x in np.linspace(0.0, 1.0, 40):
        index, _ = seg.add(0, np.array([x]), np.array([1.0]))
        seg.store.record_outcome(np.array([index]), reached_goal=x > 0.5)
    splits = seg.reward_resegment()
    assert [split.policy for split in splits] == ["B"]
    goal_side = seg.labels[:40][np.linspace(0.0, 1.0, 40) > 0.5]
    assert len(set(goal_side)) == 1
    assert seg.classify(np.array([0.9])) != seg.classify(np.array([0.1]))


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_every_datum_in_one_state_and_representatives_classify_to_it(seed):
    rng = np.random.default_rng(seed)
    seg = segmentation(dim=2, n_primitives=2, variance_threshold=1e-3, seed=seed, eps=0.05)
    for _ in range(400):
        s = rng.uniform(0, 1, size=2)
        m = int(rng.integers(2))
        sdot = np.sign(s - 0.5) * (m + 1) + 0.01 * rng.normal(size=2)
        seg.add(m, s, sdot)
        if rng.random() < 0.05:
            seg.resegment()
    seg.resegment()
    labels = seg.labels[: seg.store.n]
    assert labels.min() >= 0 and labels.max() < seg.n_states
    sizes = [len(seg.members(state)) for state in range(seg.n_states)]
    assert sum(sizes) == seg.store.n
    for i in range(seg.store.n):
        assert seg.classify(seg.store.s[i]) == labels[i]


def _goals_in_a_corner(reward_cut):
    # One primitive; goals only where x0 - x1 > 0.6, a corner of 6 of the 64 data.
    store = DataStore(np.ones(2), 1, eps=1e-6, beta=0.5, max_data=100_000)
    seg = Segmentation(store, variance_threshold=1e-4, prediction_threshold=9e-4, min_model_data=4, min_region_data=5,
                       min_outcome_support=3, min_goal_share_gap=0.3, max_states=50, rng=np.random.default_rng(0),
                       split_by=("reward",), fit_models=False, reward_cut=reward_cut)
    grid = [np.array([a, b]) for a in np.linspace(0.0, 1.0, 8) for b in np.linspace(0.05, 0.95, 8)]
    for s in grid:
        index, _ = seg.add(0, s, np.zeros(2))
        seg.store.record_outcome(np.array([index]), reached_goal=bool(s[0] - s[1] > 0.6))
    return seg, grid, seg.reward_resegment()


def test_the_oblique_reward_cut_divides_a_state_along_the_difference_that_decides_the_goal():
    seg, grid, splits = _goals_in_a_corner("oblique")
    assert sum(s[0] - s[1] > 0.6 for s in grid) == 6
    assert [split.policy for split in splits] == ["B"] and seg.n_states == 2
    goal_state = seg.classify(np.array([1.0, 0.05]))
    assert all((seg.classify(s) == goal_state) == bool(s[0] - s[1] > 0.6) for s in grid)
    # 2-means seeded at the two centroids moves to two halves of about 32 data each, whose goal
    # shares (about 0.2 and 0) differ by less than the 0.3 gap: no split.
    seg, _, splits = _goals_in_a_corner("two_means")
    assert splits == [] and seg.n_states == 1


def test_an_unknown_reward_cut_is_named():
    with pytest.raises(ValueError, match="reward_cut='kmeans'"):
        store = DataStore(np.ones(1), 1, eps=1e-6, beta=0.5, max_data=10)
        Segmentation(store, 1e-4, 9e-4, 3, 5, 3, 0.3, 50, np.random.default_rng(0), reward_cut="kmeans")

"""Section 4.2: splitting by prediction (policy A) and by reward (policy B), NN classification."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from issrl.segmentation.datastore import DataStore
from issrl.segmentation.segmentation import Segmentation


def segmentation(
    dim=1, n_primitives=1, variance_threshold=1e-4, min_region_data=5, seed=0, eps=1e-6, split_by=("prediction", "reward"),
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


def _goals_right_of_half(seg, rare):
    # 40 data on a line, a linear field; left of 0.5 every datum led 10 times elsewhere. Right of
    # it, each datum 6 times to the goal and 4 elsewhere (goal shares 0.6 against 0); or, `rare`,
    # four data well inside twice to the goal and the others there 8 times elsewhere (8 / 136 =
    # 0.06 against 0, below the gap of 0.3).
    for k, x in enumerate(np.linspace(0.0, 1.0, 40)):
        index, _ = seg.add(0, np.array([x]), np.array([1.0]))
        if x <= 0.5:
            outcomes = [False] * 10
        elif rare:
            outcomes = [True] * 2 if x > 0.6 and k % 4 == 1 else [False] * 8
        else:
            outcomes = [True] * 6 + [False] * 4
        for goal in outcomes:
            seg.store.record_outcome(np.array([index]), reached_goal=goal)
    return seg.reward_resegment()


def test_policy_b_splits_where_the_goal_shares_differ_by_the_gap_and_not_below_it():
    seg = segmentation()
    assert [split.policy for split in _goals_right_of_half(seg, rare=False)] == ["B"]
    assert seg.classify(np.array([0.9])) != seg.classify(np.array([0.1]))
    assert _goals_right_of_half(segmentation(), rare=True) == []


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

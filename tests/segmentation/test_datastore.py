"""Section 4.1: the data store and its merge rule."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from issrl.segmentation.datastore import DataStore


def store(weights=(1.0, 1.0), eps=0.5, beta=0.75, max_data=1000) -> DataStore:
    return DataStore(np.array(weights), n_primitives=3, eps=eps, beta=beta, max_data=max_data)


def test_merge_rule_keeps_beta_of_the_stored_gradient():
    data = store()
    assert data.observe(0, np.array([0.0, 0.0]), np.array([1.0, 1.0])) == (0, False)
    # |s_i - s_j| = 0.1 < eps and the same primitive: sdot_i = (1 - beta) sdot_j + beta sdot_i.
    assert data.observe(0, np.array([0.1, 0.0]), np.array([3.0, 5.0])) == (0, True)
    assert data.sdot[0] == pytest.approx([0.25 * 3 + 0.75 * 1, 0.25 * 5 + 0.75 * 1])
    assert data.count[0] == 2
    assert data.s[0] == pytest.approx([0.0, 0.0]), "the stored sensor output stays"


def test_another_primitive_or_a_far_point_registers_a_new_datum():
    data = store()
    data.observe(0, np.array([0.0, 0.0]), np.array([1.0, 1.0]))
    assert data.observe(1, np.array([0.0, 0.0]), np.array([2.0, 2.0])) == (1, False)
    assert data.observe(0, np.array([0.6, 0.0]), np.array([2.0, 2.0])) == (2, False)
    assert len(data) == 3


def test_the_norm_is_weighted():
    # Weight 10 on the first feature: 0.1 apart there is 1.0 in the norm, beyond eps = 0.5.
    data = store(weights=(10.0, 1.0))
    data.observe(0, np.array([0.0, 0.0]), np.zeros(2))
    assert data.observe(0, np.array([0.1, 0.0]), np.zeros(2)) == (1, False)
    assert data.observe(0, np.array([0.0, 0.4]), np.zeros(2)) == (0, True)


def test_the_nearest_same_primitive_datum_is_the_one_merged():
    data = store(eps=1.0)
    data.observe(0, np.array([0.0, 0.0]), np.zeros(2))
    data.observe(0, np.array([2.0, 0.0]), np.zeros(2))
    index, merged = data.observe(0, np.array([1.8, 0.1]), np.ones(2))
    assert (index, merged) == (1, True)


def test_max_data_bounds_the_store_by_forced_merges():
    data = store(eps=1e-9, max_data=5)
    rng = np.random.default_rng(0)
    for _ in range(50):
        data.observe(0, rng.uniform(size=2), np.zeros(2))
    assert len(data) == 5 and data.count[:5].sum() == 50


def test_outcomes_are_counted_per_datum():
    data = store()
    for x in (0.0, 1.0, 2.0):
        data.observe(0, np.array([x, 0.0]), np.zeros(2))
    data.record_outcome(np.array([0, 2, 2]), reached_goal=True)
    data.record_outcome(np.array([1]), reached_goal=False)
    assert data.goal_count[:3].tolist() == [1, 0, 2]
    assert data.other_count[:3].tolist() == [0, 1, 0]


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), eps=st.floats(0.05, 0.3))
def test_store_stays_bounded_when_one_region_is_visited_forever(seed, eps):
    # 3,000 observations inside one 0.5 x 0.5 region: the merge rule keeps at most an eps-packing
    # of it (points pairwise >= eps apart), per primitive.
    rng = np.random.default_rng(seed)
    data = store(eps=eps)
    for _ in range(3000):
        data.observe(int(rng.integers(3)), rng.uniform(0.0, 0.5, size=2), rng.normal(size=2))
    packing = (0.5 / eps + 1) ** 2 * 4 / np.pi + 4 * (0.5 / eps + 1)
    assert len(data) <= 3 * packing


def test_arrays_round_trip_rebuilds_the_same_lookups():
    rng = np.random.default_rng(1)
    data = store(eps=0.1)
    for _ in range(300):
        data.observe(int(rng.integers(3)), rng.uniform(size=2), rng.normal(size=2))
    copy = DataStore.from_arrays(data.arrays(), data.weights, 3, 0.1, 0.75, 1000)
    for _ in range(50):
        m, s, sdot = int(rng.integers(3)), rng.uniform(size=2), rng.normal(size=2)
        assert copy.observe(m, s, sdot) == data.observe(m, s, sdot)

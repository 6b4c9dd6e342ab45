"""Nearest-neighbour lookups against brute force."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from issrl.segmentation.nearest import IncrementalNearest


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 1000), n=st.integers(1, 400))
def test_nearest_matches_brute_force_across_rebuilds(seed, n):
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(n, 3))
    index = IncrementalNearest(3, min_buffer=16)
    for i, p in enumerate(points):
        index.add(p, i)
    for q in rng.normal(size=(10, 3)):
        distance, payload = index.nearest(q)
        brute = np.linalg.norm(points - q, axis=1)
        assert np.isclose(distance, brute.min())
        assert np.isclose(brute[payload], brute.min())


def test_empty_index_answers_nothing():
    assert IncrementalNearest(2).nearest(np.zeros(2)) == (np.inf, -1)

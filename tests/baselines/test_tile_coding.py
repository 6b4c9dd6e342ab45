"""The tile coder: one active feature per tiling, offsets along (1, 3, 5, ...), generalisation."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from issrl.baselines import TileCoder


def test_offsets_follow_the_displacement_vector_by_hand():
    # 2-D, 4 tilings of 2 x 2 tiles over the unit square: a cell is 0.5 wide, tiling t is shifted
    # by (t * (1, 3) mod 4) / 4 cells: (0, 0), (1/4, 3/4), (1/2, 1/2), (3/4, 1/4); 3 x 3 cells each.
    coder = TileCoder(low=[0.0, 0.0], high=[1.0, 1.0], tiles=2, tilings=4)
    assert coder.n_features == 4 * 9
    # (0.3, 0.3) scaled to cells is (0.6, 0.6); shifted: (0.6, 0.6), (0.85, 1.35), (1.1, 1.1), (1.35, 0.85).
    expected = [0 * 9 + 0 * 3 + 0, 1 * 9 + 0 * 3 + 1, 2 * 9 + 1 * 3 + 1, 3 * 9 + 1 * 3 + 0]
    assert coder.active([0.3, 0.3]).tolist() == expected


@given(st.lists(st.floats(-5, 5, allow_nan=False), min_size=3, max_size=3), st.integers(1, 9), st.integers(1, 16))
def test_a_point_activates_one_feature_per_tiling(point, tiles, tilings):
    coder = TileCoder(low=[-1.0, 0.0, 2.0], high=[1.0, 1.0, 4.0], tiles=tiles, tilings=tilings)
    active = coder.active(point)
    assert active.shape == (tilings,)
    assert np.all(active // coder.features_per_tiling == np.arange(tilings))
    assert np.all((active >= 0) & (active < coder.n_features))


def test_nearby_points_share_more_features_than_distant_ones():
    coder = TileCoder(low=[0.0], high=[1.0], tiles=4, tilings=8)
    origin = set(coder.active([0.5]).tolist())
    shared = [len(origin & set(coder.active([0.5 + d]).tolist())) for d in (0.0, 0.03, 0.1, 0.2, 0.3)]
    assert shared[0] == 8 and shared == sorted(shared, reverse=True) and shared[-1] == 0


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [({"tiles": 0}, "tiles"), ({"tilings": 0}, "tilings"), ({"high": [-1.0]}, "exceed"), ({"low": [np.nan]}, "finite")],
)
def test_bad_settings_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        TileCoder(**{"low": [-1.0], "high": [1.0], **kwargs})


def test_bad_points_are_refused():
    coder = TileCoder(low=[0.0, 0.0], high=[1.0, 1.0])
    with pytest.raises(ValueError, match="non-finite"):
        coder.active([0.5, np.inf])
    with pytest.raises(ValueError, match="3 values"):
        coder.active([0.5, 0.5, 0.5])

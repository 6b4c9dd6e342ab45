"""Tile coding (CMAC, the paper's refs. 6-8): overlapping grids that turn a point into a few active features.

`tilings` grids of `tiles` cells per dimension cover the box [low, high]; each is shifted against
the first by a fraction of a cell along the displacement vector (1, 3, 5, ...) (Miller & Glanz,
1996; Sutton & Barto, 2018, section 9.5.4), tiling t by (t * d_k mod tilings) / tilings of a cell
along dimension k. A point activates exactly one cell of every tiling, so `active` returns
`tilings` feature indices; nearby points share most of them, which is how a linear function of
the features generalises. Each tiling has `tiles + 1` cells per dimension so that its shifted grid
still covers the box; points outside the box count as on its border.

No maintained package on PyPI offers this (Sutton's `tiles3` is a file to copy, with hashing);
this one indexes every cell densely, so two points share a feature only if they share the cell.
"""

from __future__ import annotations

import numpy as np

__all__ = ["TileCoder"]


class TileCoder:
    """Dense tile coder over a box.

    Args:
        low, high: the box's corners (one value per dimension).
        tiles: cells per dimension of one tiling (an int for all dimensions, or one per dimension).
        tilings: number of offset tilings (a power of two at least 4 x dimensions is the usual
            advice for the displacement vector (1, 3, 5, ...) to spread the offsets well).

    >>> coder = TileCoder(low=[0.0], high=[1.0], tiles=2, tilings=2)
    >>> coder.active([0.1]).tolist(), coder.active([0.3]).tolist()
    ([0, 3], [0, 4])
    """

    def __init__(self, low: object, high: object, tiles: int | tuple[int, ...] = 8, tilings: int = 8) -> None:
        self.low = np.asarray(low, dtype=np.float64).reshape(-1)
        self.high = np.asarray(high, dtype=np.float64).reshape(-1)
        dim = len(self.low)
        if self.high.shape != (dim,) or not (np.all(np.isfinite(self.low)) and np.all(np.isfinite(self.high))):
            raise ValueError(f"low={low!r} and high={high!r} must be finite vectors of one length")
        if not np.all(self.high > self.low):
            raise ValueError(f"every high must exceed its low: low={low!r}, high={high!r}")
        self.tiles = np.broadcast_to(np.asarray(tiles, dtype=np.int64), (dim,)).copy()
        if np.any(self.tiles < 1):
            raise ValueError(f"tiles={tiles!r} must be positive")
        if not isinstance(tilings, int) or isinstance(tilings, bool) or tilings < 1:
            raise ValueError(f"tilings={tilings!r} must be a positive integer")
        self.tilings = tilings
        displacement = 2 * np.arange(dim) + 1
        # offsets[t, k]: tiling t's shift along dimension k, in cells.
        self._offsets = (np.outer(np.arange(tilings), displacement) % tilings) / tilings
        cells = self.tiles + 1
        self._strides = np.concatenate([np.cumprod(cells[::-1])[::-1][1:], [1]]).astype(np.int64)
        self.features_per_tiling = int(np.prod(cells))
        self._tiling_base = np.arange(tilings, dtype=np.int64) * self.features_per_tiling
        self._scale = self.tiles / (self.high - self.low)

    @property
    def n_features(self) -> int:
        """Features in all: tilings x (tiles + 1)^dimensions."""
        return self.tilings * self.features_per_tiling

    def active(self, point: object) -> np.ndarray:
        """The `tilings` active feature indices of a point, one per tiling, in tiling order."""
        x = np.asarray(point, dtype=np.float64).reshape(-1)
        if x.shape != self.low.shape:
            raise ValueError(f"point has {x.size} values, the coder {self.low.size}")
        if not np.all(np.isfinite(x)):
            raise ValueError(f"point {x.tolist()} holds a non-finite value")
        scaled = np.clip((x - self.low) * self._scale, 0.0, self.tiles)
        cells = np.floor(scaled + self._offsets).astype(np.int64)
        return self._tiling_base + cells @ self._strides

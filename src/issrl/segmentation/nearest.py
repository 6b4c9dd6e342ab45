"""Nearest-neighbour lookups over a growing point set: a k-d tree plus a small recent buffer.

The data store (section 4.1) and the NN classification of states (section 4.2) both ask, at
every control step, for the stored point nearest a new sensor output, while points keep being
added. Rebuilding a `scipy.spatial.cKDTree` on every insert would cost O(n log n) per step; instead
new points wait in a buffer that is searched with one vectorised distance computation, and the
tree is rebuilt when the buffer grows past a fraction of the tree (amortised O(log n) per insert).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

__all__ = ["IncrementalNearest"]


class IncrementalNearest:
    """Nearest stored point to a query, over points that are only ever appended.

    Points are given in the metric's coordinates already (the weighted norm's scaling applied),
    each with an integer payload (the caller's index of that point).

    Args:
        dim: dimension of the points.
        min_buffer, max_buffer, buffer_fraction: the buffer is folded into the tree once it
            holds `buffer_fraction` of the tree's size, clamped to [min_buffer, max_buffer]
            (amortised rebuild cost against the cost of scanning the buffer at every query).
    """

    def __init__(self, dim: int, min_buffer: int = 32, max_buffer: int = 256, buffer_fraction: float = 0.125) -> None:
        self.dim = dim
        self.min_buffer = min_buffer
        self.max_buffer = max_buffer
        self.buffer_fraction = buffer_fraction
        self._tree: cKDTree | None = None
        self._tree_ids = np.empty(0, dtype=np.int64)
        self._buffer = np.empty((16, dim))
        self._buffer_ids = np.empty(16, dtype=np.int64)
        self._buffered = 0
        self._tree_points = np.empty((0, dim))
        self.version = 0
        """Bumped by every insertion, so callers can tell whether a cached answer is current."""

    def __len__(self) -> int:
        return len(self._tree_ids) + self._buffered

    def add(self, point: np.ndarray, payload: int) -> None:
        """Append one point (already in metric coordinates) with its payload."""
        if self._buffered == len(self._buffer):
            self._buffer = np.concatenate([self._buffer, np.empty_like(self._buffer)])
            self._buffer_ids = np.concatenate([self._buffer_ids, np.empty_like(self._buffer_ids)])
        self._buffer[self._buffered] = point
        self._buffer_ids[self._buffered] = payload
        self._buffered += 1
        self.version += 1
        if self._buffered >= min(self.max_buffer, max(self.min_buffer, self.buffer_fraction * len(self._tree_ids))):
            self._rebuild()

    def _rebuild(self) -> None:
        self._tree_points = np.concatenate([self._tree_points, self._buffer[: self._buffered]])
        self._tree_ids = np.concatenate([self._tree_ids, self._buffer_ids[: self._buffered]])
        self._tree = cKDTree(self._tree_points)
        self._buffered = 0

    def within(self, point: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
        """Distances and payloads of every stored point closer than `radius` (in no set order).

        A ball query costs far less than a nearest-neighbour query in scipy, and in a long run
        most sensor outputs fall within the merge radius of stored data, so this is the hot path.
        """
        distances, payloads = np.empty(0), np.empty(0, dtype=np.int64)
        if self._tree is not None:
            hits = np.asarray(self._tree.query_ball_point(point, radius), dtype=np.intp)
            if len(hits):
                diff = self._tree_points[hits] - point
                distances = np.sqrt(np.einsum("ij,ij->i", diff, diff))
                payloads = self._tree_ids[hits]
        if self._buffered:
            diff = self._buffer[: self._buffered] - point
            dist = np.sqrt(np.einsum("ij,ij->i", diff, diff))
            close = dist < radius
            if close.any():
                distances = np.concatenate([distances, dist[close]])
                payloads = np.concatenate([payloads, self._buffer_ids[: self._buffered][close]])
        inside = distances < radius  # the tree's ball is closed, the merge rule's is open
        return distances[inside], payloads[inside]

    def nearest(self, point: np.ndarray) -> tuple[float, int]:
        """(distance, payload) of the nearest stored point; (inf, -1) when empty.

        On a tie between the tree and the buffer the tree's point wins. The rebuild schedule
        depends only on the sequence of insertions, so equal histories give equal answers.
        """
        best_d, best_id = np.inf, -1
        if self._tree is not None:
            d, i = self._tree.query(point)
            best_d, best_id = float(d), int(self._tree_ids[i])
        if self._buffered:
            diff = self._buffer[: self._buffered] - point
            dist = np.sqrt(np.einsum("ij,ij->i", diff, diff))
            j = int(np.argmin(dist))
            if dist[j] < best_d:
                best_d, best_id = float(dist[j]), int(self._buffer_ids[j])
        return best_d, best_id

"""The data store of section 4.1: triplets (primitive, sensor output, gradient) and the merge rule.

Takahashi, Asada and Hosoda (IROS 1996), section 4.1: a datum d_i = (m_i, s_i, sdot_i). When a new
observation (m_j, s_j, sdot_j) arrives,

    if |s_i - s_j| < eps and m_i == m_j:   sdot_i <- (1 - beta) sdot_j + beta sdot_i
    else:                                  register s_j as a new datum,

with |.| a weighted Euclidean norm. Note which term carries beta: the stored gradient keeps the
share beta, the new one gets 1 - beta (the paper's own form). The nearest stored datum of the same
primitive is the candidate i, found with a k-d tree per primitive (`IncrementalNearest`).

Each datum also counts how often it was observed (`count`) and how the macro actions that passed
through it ended (`goal_count`, `other_count`, for the reward split of section 4.2), and, beyond
the paper, the discounted returns that followed them (`return_sum`, `return_count`, for the value
split) and the discounted returns from the control step each was stored at (`step_return_sum`,
`step_return_count`, for the tie split).
"""

from __future__ import annotations

import numpy as np

from issrl.segmentation.nearest import IncrementalNearest

__all__ = ["DataStore"]


class DataStore:
    """Stored data with the merge rule, in a weighted Euclidean norm.

    Args:
        weights: per-feature weights of the norm, |x|_W = sqrt(sum_k (w_k x_k)^2).
        n_primitives: number of action primitives.
        eps: similarity threshold of the merge rule, in weighted units.
        beta: share of the stored gradient kept on a merge, 0 < beta < 1.
        max_data: hard bound on the number of data; once reached, every new observation merges
            into its nearest same-primitive datum whatever the distance, so memory stays bounded
            on arbitrarily long runs (the merge rule alone bounds it on a bounded sensor space).
    """

    def __init__(self, weights: np.ndarray, n_primitives: int, eps: float, beta: float, max_data: int) -> None:
        self.weights = np.asarray(weights, dtype=np.float64)
        self.dim = len(self.weights)
        self.n_primitives = n_primitives
        self.eps = eps
        self.beta = beta
        self.max_data = max_data
        capacity = 256
        self.s = np.empty((capacity, self.dim))
        self.sdot = np.empty((capacity, self.dim))
        self.primitive = np.empty(capacity, dtype=np.int64)
        self.count = np.empty(capacity, dtype=np.int64)
        self.goal_count = np.empty(capacity, dtype=np.int64)
        self.other_count = np.empty(capacity, dtype=np.int64)
        self.return_sum = np.empty(capacity)
        self.return_count = np.empty(capacity, dtype=np.int64)
        self.step_return_sum = np.empty(capacity)
        self.step_return_count = np.empty(capacity, dtype=np.int64)
        self.n = 0
        self._by_primitive = [IncrementalNearest(self.dim) for _ in range(n_primitives)]

    def __len__(self) -> int:
        return self.n

    def reweigh(self, weights: np.ndarray) -> None:
        """Measure in the norm with `weights` from now on: the stored data are re-indexed in it."""
        self.weights = np.asarray(weights, dtype=np.float64)
        self._by_primitive = [IncrementalNearest(self.dim) for _ in range(self.n_primitives)]
        for i in range(self.n):
            self._by_primitive[int(self.primitive[i])].add(self.scaled(self.s[i]), i)

    def scaled(self, s: np.ndarray) -> np.ndarray:
        """Coordinates in which the weighted norm is the Euclidean one."""
        return np.asarray(s, dtype=np.float64) * self.weights

    def observe(
        self,
        primitive: int,
        s: np.ndarray,
        sdot: np.ndarray,
        candidates: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> tuple[int, bool]:
        """Apply the merge rule to one observation.

        Args:
            primitive, s, sdot: the observation (m_j, s_j, sdot_j).
            candidates: optionally, every stored datum of any primitive closer than eps, as
                (distances, indices). They settle the rule without a lookup of the store's own:
                the nearest listed datum of the same primitive is the one to merge into, and if
                none is listed the observation is new (unless the store is full).

        Returns:
            (index, merged): the datum that now holds the observation, and whether it was merged
            into an existing datum (True) or registered as a new one (False).
        """
        distance, nearest = self._nearest_same_primitive(primitive, s, candidates)
        if nearest >= 0 and (distance < self.eps or self.n >= self.max_data):
            self.sdot[nearest] = (1.0 - self.beta) * sdot + self.beta * self.sdot[nearest]
            self.count[nearest] += 1
            return nearest, True
        return self._register(primitive, s, sdot), False

    def _nearest_same_primitive(
        self, primitive: int, s: np.ndarray, candidates: tuple[np.ndarray, np.ndarray] | None
    ) -> tuple[float, int]:
        if candidates is not None:
            distances, indices = candidates
            same = (self.primitive[indices] == primitive).nonzero()[0]
            if len(same):
                j = same[distances[same].argmin()]
                return float(distances[j]), int(indices[j])
            if self.n < self.max_data:
                return np.inf, -1
        return self._by_primitive[primitive].nearest(self.scaled(s))

    def _register(self, primitive: int, s: np.ndarray, sdot: np.ndarray) -> int:
        if self.n == len(self.s):
            self._grow()
        i = self.n
        self.s[i] = s
        self.sdot[i] = sdot
        self.primitive[i] = primitive
        self.count[i] = 1
        self.goal_count[i] = 0
        self.other_count[i] = 0
        self.return_sum[i] = 0.0
        self.return_count[i] = 0
        self.step_return_sum[i] = 0.0
        self.step_return_count[i] = 0
        self.n += 1
        self._by_primitive[primitive].add(self.scaled(s), i)
        return i

    def _grow(self) -> None:
        for name in ("s", "sdot", "primitive", "count", "goal_count", "other_count", "return_sum", "return_count",
                     "step_return_sum", "step_return_count"):
            array = getattr(self, name)
            setattr(self, name, np.concatenate([array, np.empty_like(array)]))

    def record_outcome(self, indices: np.ndarray, reached_goal: bool) -> None:
        """Count one macro-action outcome for the data it passed through (reward split, 4.2)."""
        target = self.goal_count if reached_goal else self.other_count
        np.add.at(target, np.asarray(indices, dtype=np.int64), 1)

    def record_return(self, indices: np.ndarray, value: float) -> None:
        """Add one discounted return (of the macro action that passed through the data, to the
        end of its trial) to each datum listed (value split, beyond the paper)."""
        indices = np.asarray(indices, dtype=np.int64)
        np.add.at(self.return_sum, indices, value)
        np.add.at(self.return_count, indices, 1)

    def record_step_returns(self, indices: np.ndarray, values: np.ndarray) -> None:
        """Add to each datum listed the discounted return from the control step it was stored at, to
        the end of its trial (the tie split, beyond the paper); a datum may be listed more than once."""
        indices = np.asarray(indices, dtype=np.int64)
        np.add.at(self.step_return_sum, indices, np.asarray(values, dtype=np.float64))
        np.add.at(self.step_return_count, indices, 1)

    # ------------------------------------------------------------------ persistence
    def arrays(self) -> dict[str, np.ndarray]:
        """The stored data as plain arrays (for saving)."""
        n = self.n
        return {
            "data_s": self.s[:n].copy(),
            "data_sdot": self.sdot[:n].copy(),
            "data_primitive": self.primitive[:n].copy(),
            "data_count": self.count[:n].copy(),
            "data_goal_count": self.goal_count[:n].copy(),
            "data_other_count": self.other_count[:n].copy(),
            "data_return_sum": self.return_sum[:n].copy(),
            "data_return_count": self.return_count[:n].copy(),
            "data_step_return_sum": self.step_return_sum[:n].copy(),
            "data_step_return_count": self.step_return_count[:n].copy(),
        }

    @classmethod
    def from_arrays(
        cls, arrays: dict[str, np.ndarray], weights: np.ndarray, n_primitives: int, eps: float, beta: float, max_data: int
    ) -> DataStore:
        """Rebuild a store from `arrays()` output; the k-d trees are rebuilt in insertion order.

        Arrays that do not fit together raise a ValueError naming the array. A model saved before
        returns (or step returns) were recorded has none: its data start with none.
        """
        n, dim = len(arrays["data_s"]), len(weights)
        arrays = {**{name: np.zeros(n) for name in ("data_return_sum", "data_step_return_sum")},
                  **{name: np.zeros(n, dtype=np.int64) for name in ("data_return_count", "data_step_return_count")},
                  **arrays}
        names = ("data_s", "data_sdot", "data_primitive", "data_count", "data_goal_count", "data_other_count",
                 "data_return_sum", "data_return_count", "data_step_return_sum", "data_step_return_count")
        for name in names:
            shape = (n, dim) if name in ("data_s", "data_sdot") else (n,)
            if arrays[name].shape != shape:
                raise ValueError(f"saved array {name!r} has shape {arrays[name].shape}, expected {shape}")
        primitives = arrays["data_primitive"].astype(np.int64)
        if n and (primitives.min() < 0 or primitives.max() >= n_primitives):
            raise ValueError("saved primitives are out of range")
        store = cls(weights, n_primitives, eps, beta, max_data)
        for s, sdot, m in zip(arrays["data_s"], arrays["data_sdot"], arrays["data_primitive"]):
            store._register(int(m), s, sdot)
        store.count[: store.n] = arrays["data_count"]
        store.goal_count[: store.n] = arrays["data_goal_count"]
        store.other_count[: store.n] = arrays["data_other_count"]
        store.return_sum[: store.n] = arrays["data_return_sum"]
        store.return_count[: store.n] = arrays["data_return_count"]
        store.step_return_sum[: store.n] = arrays["data_step_return_sum"]
        store.step_return_count[: store.n] = arrays["data_step_return_count"]
        return store

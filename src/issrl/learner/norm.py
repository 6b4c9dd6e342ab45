"""The weighted norm of section 4.1, |x|_W = sqrt(sum_k (w_k x_k)^2), and where its weights come from.

The paper measures every distance (the merge rule, eq. 2, how far an action moved) in the robot's
image features, whose ranges it knows. A task says its weights (`TaskFacts.feature_weights`), or
its observation space's bounds give them, 1 / (high - low). Where a bound is missing (gymnasium
writes "no bound" as +-inf or as float32's largest number: CartPole's velocities), the weights
follow the data instead, as the merge radius does (`issrl.learner.scales`): each is 1 / the range
its feature has covered by the end of the first trial after which it covers one, and 0 until then,
so that the learner's run does not depend on the units of its inputs.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = ["UNBOUNDED", "Norm", "bounds_weights"]

UNBOUNDED = 1e30
"""A bound at or beyond this magnitude is no bound (float32's largest number is 3.4e38)."""


def bounds_weights(low: np.ndarray, high: np.ndarray) -> np.ndarray | None:
    """1 / (high - low) per feature, or None if any feature lacks a usable bound.

    >>> bounds_weights(np.array([0.0, -2.0]), np.array([4.0, 2.0])).tolist()
    [0.25, 0.25]
    >>> bounds_weights(np.array([0.0, -np.inf]), np.array([1.0, np.inf])) is None
    True
    """
    low, high = np.asarray(low, dtype=np.float64), np.asarray(high, dtype=np.float64)
    usable = np.isfinite(low) & np.isfinite(high) & (np.abs(low) < UNBOUNDED) & (np.abs(high) < UNBOUNDED)
    if not np.all(usable & (high > low)):
        return None
    return 1.0 / (high - low)


class Norm:
    """The norm's weights in use: each known (given, from the bounds, or read from the data) or
    still unknown, then 0, so that distances along a feature do not count before its scale is
    known and the learner's choices do not depend on its units.

    A feature's weight is read from the data at the end of the first trial after which the
    observations seen so far (every trial's, until then) cover a range of it: 1 / that range.
    """

    def __init__(self, weights: np.ndarray, known: np.ndarray) -> None:
        self.weights = np.asarray(weights, dtype=np.float64)
        self.known = np.asarray(known, dtype=bool)
        self.low = np.full(len(self.weights), np.inf)
        self.high = np.full(len(self.weights), -np.inf)
        """The range of the observations seen while a weight is unknown."""

    @classmethod
    def for_space(cls, given: Sequence[float] | None, low: np.ndarray, high: np.ndarray) -> Norm:
        """The norm of a task: the `given` weights, else the bounds', else each read from the data."""
        if given is not None:
            weights = np.asarray(given, dtype=np.float64)
            return cls(weights, np.ones(len(weights), dtype=bool))
        from_bounds = bounds_weights(low, high)
        if from_bounds is not None:
            return cls(from_bounds, np.ones(len(from_bounds), dtype=bool))
        dim = int(np.size(low))
        return cls(np.zeros(dim), np.zeros(dim, dtype=bool))

    @property
    def complete(self) -> bool:
        """Whether every weight is known."""
        return bool(self.known.all())

    def learn(self, observations: Sequence[np.ndarray]) -> bool:
        """Take in one trial's observations (rows) and read the weights their range now gives;
        whether any weight changed.

        >>> norm = Norm.for_space(None, np.full(2, -np.inf), np.full(2, np.inf))
        >>> norm.learn([np.array([0.0, 1.0]), np.array([4.0, 1.0])]), norm.weights.tolist()
        (True, [0.25, 0.0])
        >>> norm.learn([np.array([1.0, 3.0])]), norm.weights.tolist()  # the second feature's range: 1 .. 3
        (True, [0.25, 0.5])
        """
        if self.complete:
            return False
        rows = np.asarray(observations, dtype=np.float64).reshape(-1, len(self.weights))
        self.low = np.minimum(self.low, rows.min(axis=0, initial=np.inf))
        self.high = np.maximum(self.high, rows.max(axis=0, initial=-np.inf))
        found = ~self.known & (self.high > self.low)
        if not found.any():
            return False
        self.weights = self.weights.copy()
        self.weights[found] = 1.0 / (self.high[found] - self.low[found])
        self.known = self.known | found
        return True

    def to_dict(self) -> dict[str, Any]:
        def finite(values: np.ndarray) -> list[float | None]:  # JSON has no infinity
            return [float(v) if np.isfinite(v) else None for v in values]

        return {"weights": self.weights.tolist(), "known": self.known.tolist(),
                "low": finite(self.low), "high": finite(self.high)}

    def restore(self, document: dict[str, Any]) -> None:
        """Take up `to_dict`'s document in place (the state space and the actions hold this norm),
        refusing one that does not fit."""
        unseen = {"low": np.inf, "high": -np.inf}
        arrays = [np.asarray(document["weights"], dtype=np.float64), np.asarray(document["known"], dtype=bool)]
        arrays += [np.array([unseen[k] if v is None else v for v in document[k]], dtype=np.float64) for k in unseen]
        if any(a.shape != self.weights.shape for a in arrays) or not np.all(np.isfinite(arrays[0])) or np.any(arrays[0] < 0):
            raise ValueError(f"saved norm weights {document['weights']!r} are not {len(self.weights)} non-negative numbers")
        self.weights, self.known, self.low, self.high = arrays

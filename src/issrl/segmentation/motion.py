"""The motion split's cut: where a primitive moves a sensor output one way on one side and the
other way on the other (beyond the paper).

Section 4.1 stores, for each datum, the sensor output's rate of change sdot under a primitive.
Policy A splits a state where a linear model of sdot misfits; on MountainCar-v0 and Acrobot-v1 that
is where the dynamics bend, never at a velocity's sign, which is where the push should change (and
where x' = v, the position's rate, changes sign). The motion split reads the same data for the
sign of each sdot component instead: in a state where one primitive moves feature i up for some
data and down for others, the threshold along one sensor axis that best tells the two apart cuts
the state, if it tells them apart well. A state is then a region where every primitive moves every
sensor output one way, what qualitative physics calls a qualitative state.

The rule's three constants were set once, by reasoning, and not searched (README, "The motion
split"):

- a component moves when |sdot_i| exceeds `MOVING_SHARE` of that component's median |sdot| over
  all data (below it the sign is mostly noise);
- its signs are mixed when the rarer sign holds at least `MIN_MINORITY` of the moving data;
- the cut is kept when the side of the threshold gives the sign of at least `MIN_ACCURACY` of them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["MIN_ACCURACY", "MIN_MINORITY", "MOVING_SHARE", "SignCut", "best_sign_cut", "moving", "signs_mixed"]

MOVING_SHARE = 0.1
MIN_MINORITY = 0.2
MIN_ACCURACY = 0.9


@dataclass(frozen=True)
class SignCut:
    """A threshold on one axis of the scaled sensor space: the side of x is `x[axis] > threshold`."""

    axis: int
    threshold: float
    accuracy: float
    """The share of the data whose sign the side gives (either side may be the positive one)."""

    def beyond(self, points: np.ndarray) -> np.ndarray:
        """Whether each row of `points` (scaled) lies beyond the threshold."""
        return np.asarray(points)[:, self.axis] > self.threshold


def moving(sdot: np.ndarray, scale: float) -> np.ndarray:
    """Which rates of one component move: |sdot| above `MOVING_SHARE` x `scale` (the component's
    median |sdot|).

    >>> moving(np.array([1.0, -1.0, 0.01, 2.0]), scale=1.0).tolist()
    [True, True, False, True]
    """
    return np.abs(sdot) > MOVING_SHARE * scale


def signs_mixed(positive: np.ndarray) -> bool:
    """Whether neither sign holds less than `MIN_MINORITY` of the moving rates' signs.

    >>> signs_mixed(np.array([True, False, True])), signs_mixed(np.array([True] * 5 + [False]))
    (True, False)
    """
    share = float(np.mean(positive)) if len(positive) else 0.0
    return min(share, 1.0 - share) >= MIN_MINORITY


def best_sign_cut(points: np.ndarray, positive: np.ndarray) -> SignCut | None:
    """The threshold along one axis whose sides best give the signs `positive` of the data at
    `points` (n, d): the largest share of data on their sign's side, either side positive; the
    threshold midway between the two projections it falls between. None if no axis has two
    distinct values.

    >>> x = np.array([[0.0, 3.0], [1.0, 1.0], [2.0, 2.0], [3.0, 0.0]])
    >>> best_sign_cut(x, np.array([False, False, True, True]))   # along x0, between 1 and 2: all right
    SignCut(axis=0, threshold=1.5, accuracy=1.0)
    """
    points = np.asarray(points, dtype=np.float64)
    y = np.asarray(positive, dtype=np.float64)
    n = len(y)
    below = np.arange(1, n + 1)
    best: SignCut | None = None
    for axis in range(points.shape[1]):
        order = np.argsort(points[:, axis], kind="stable")
        projected = points[order, axis]
        positive_below = np.cumsum(y[order])
        negative_below = below - positive_below
        positive_above = positive_below[-1] - positive_below
        negative_above = (n - below) - positive_above
        right = np.maximum(negative_below + positive_above, positive_below + negative_above) / n
        # A threshold can only fall between two distinct projections.
        right = np.where(np.append(np.diff(projected) > 0, False), right, -1.0)
        i = int(np.argmax(right))
        if right[i] >= 0 and (best is None or right[i] > best.accuracy):
            best = SignCut(axis, float(0.5 * (projected[i] + projected[i + 1])), float(right[i]))
    return best

"""The motion split's cut: where a sensor output's motion reverses, or a primitive's motion of it
stops (beyond the paper).

Section 4.1 stores, for each datum, the sensor output's rate of change sdot under a primitive.
Policy A splits a state where a linear model of sdot misfits; on MountainCar-v0 and Acrobot-v1 that
is where the dynamics bend, never at a velocity's sign, which is where the push should change (and
where x' = v, the position's rate, changes sign). The motion split reads the same data for the
qualitative value of each sdot component instead (+, - or still), and cuts a state along the
sensor axis threshold that best tells two of them apart, if it tells them apart well:

- **a reversal**: over all of the state's data, whichever primitive made them, the moving rates
  of output i are positive on one side and negative on the other. The state, not the choice of
  primitive, then decides which way the output moves (MountainCar's x' = v at v = 0). A
  primitive's own reversal is not enough: where each primitive reverses an output at another
  place (MountainCar's v' along x, where the push outweighs the slope or not) the pooled rates
  do not split cleanly, and such cuts, which do not change the best push, slowed learning
  (docs/research-log.md, "The motion split, pooled");
- **a stop**: one primitive moves output i on one side and leaves it still on the other (a wall:
  the point task of the tests, where every primitive moves the point one way everywhere and only
  policy A cut the room before).

A state is then close to what qualitative physics calls a qualitative state. The rule's three
constants were set once, by reasoning, and not searched (docs/research-log.md, "The motion split as first
built"):

- a component moves when |sdot_i| exceeds `MOVING_SHARE` of that component's median |sdot| over
  all data (below it the sign is mostly noise);
- two qualitative values are mixed when the rarer holds at least `MIN_MINORITY` of the data;
- the cut is kept when the side of the threshold gives the value of at least `MIN_ACCURACY` of them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["MIN_ACCURACY", "MIN_MINORITY", "MOVING_SHARE", "AxisCut", "CutSide", "best_axis_cut", "best_motion_cut", "mixed",
           "moving"]

MOVING_SHARE = 0.1
MIN_MINORITY = 0.2
MIN_ACCURACY = 0.9


@dataclass(frozen=True)
class AxisCut:
    """A threshold on one axis of the scaled sensor space: the side of x is `x[axis] > threshold`."""

    axis: int
    threshold: float
    accuracy: float
    """The share of the data whose label the side gives (either side may be the true one)."""

    def beyond(self, points: np.ndarray) -> np.ndarray:
        """Whether each row of `points` (scaled) lies beyond the threshold."""
        return np.asarray(points)[:, self.axis] > self.threshold

    def sides(self) -> tuple[CutSide, CutSide]:
        """The side below the threshold and the side beyond it."""
        return CutSide(self.axis, self.threshold, False), CutSide(self.axis, self.threshold, True)


@dataclass(frozen=True)
class CutSide:
    """One side of a motion split's threshold. The cut binds beyond the data that made it: a place
    belongs to a state on this side only if it is on this side (`Segmentation.classify`), so the
    cut holds where the robot had not been when it was made.

    >>> CutSide(axis=0, threshold=0.5, beyond=True).holds(np.array([[1.0, 0.0], [0.0, 9.0]])).tolist()
    [True, False]
    """

    axis: int
    threshold: float
    beyond: bool

    def holds(self, points: np.ndarray) -> np.ndarray:
        """Whether each row of `points` (scaled) is on this side."""
        return (np.asarray(points)[:, self.axis] > self.threshold) == self.beyond


def moving(sdot: np.ndarray, scale: float) -> np.ndarray:
    """Which rates of one component move: |sdot| above `MOVING_SHARE` x `scale` (the component's
    median |sdot|).

    >>> moving(np.array([1.0, -1.0, 0.01, 2.0]), scale=1.0).tolist()
    [True, True, False, True]
    """
    return np.abs(sdot) > MOVING_SHARE * scale


def mixed(labels: np.ndarray) -> bool:
    """Whether neither value of `labels` holds less than `MIN_MINORITY` of them.

    >>> mixed(np.array([True, False, True])), mixed(np.array([True] * 5 + [False]))
    (True, False)
    """
    share = float(np.mean(labels)) if len(labels) else 0.0
    return min(share, 1.0 - share) >= MIN_MINORITY


def best_axis_cut(points: np.ndarray, labels: np.ndarray) -> AxisCut | None:
    """The threshold along one axis whose sides best give the boolean `labels` of the data at
    `points` (n, d): the largest share of data on their label's side, either side true; the
    threshold midway between the two projections it falls between; of equals, the lowest axis and
    the lowest threshold. None if no axis has two distinct values.

    >>> x = np.array([[0.0, 3.0], [1.0, 1.0], [2.0, 2.0], [3.0, 0.0]])
    >>> best_axis_cut(x, np.array([False, False, True, True]))   # along x0, between 1 and 2: all right
    AxisCut(axis=0, threshold=1.5, accuracy=1.0)
    """
    points = np.asarray(points, dtype=np.float64)
    return _best_cut_among(points, _axis_orders(points), np.ones(len(points), dtype=bool), np.asarray(labels, dtype=bool))


def _axis_orders(points: np.ndarray) -> np.ndarray:
    """Each axis's stable sort order of the rows of `points` (n, d), as (d, n): sorted once per
    state, read for every candidate of `best_motion_cut`."""
    return np.argsort(points, axis=0, kind="stable").T


def _best_cut_among(points: np.ndarray, orders: np.ndarray, among: np.ndarray, labels: np.ndarray) -> AxisCut | None:
    """`best_axis_cut` of the rows `among` (a mask) with their `labels` (indexed like `points`),
    every axis at once, from `_axis_orders(points)`: filtering an axis's stable order of all rows
    to `among` gives the stable order of those rows, so nothing is sorted again."""
    n = int(among.sum())
    d = orders.shape[0]
    if n < 2:
        return None
    order = orders[among[orders]].reshape(d, n)   # every axis keeps the same n rows
    projected = np.take_along_axis(points.T, order, axis=1)
    true_below = np.cumsum(labels[order], axis=1, dtype=np.float64)
    below = np.arange(1, n + 1)
    false_below = below - true_below
    true_above = true_below[:, -1:] - true_below
    false_above = (n - below) - true_above
    right = np.maximum(false_below + true_above, true_below + false_above) / n
    # A threshold can only fall between two distinct projections.
    distinct = np.zeros((d, n), dtype=bool)
    distinct[:, :-1] = np.diff(projected, axis=1) > 0
    right = np.where(distinct, right, -1.0)
    at = np.argmax(right, axis=1)
    best_of_axis = right[np.arange(d), at]
    axis = int(np.argmax(best_of_axis))
    if best_of_axis[axis] < 0:
        return None
    i = int(at[axis])
    return AxisCut(axis, float(0.5 * (projected[axis, i] + projected[axis, i + 1])), float(best_of_axis[axis]))


def best_motion_cut(points: np.ndarray, sdot: np.ndarray, primitives: np.ndarray, n_primitives: int,
                    scale: np.ndarray, least: int) -> AxisCut | None:
    """The motion split's cut of one state, or None.

    Args:
        points: the state's data, scaled (n, d).
        sdot: their rates (n, d).
        primitives: the primitive of each datum.
        n_primitives: how many primitives there are.
        scale: each component's median |sdot| over all data (`moving`).
        least: the data a candidate needs: moving rates for a reversal, a primitive's data for a stop.

    For each component, a reversal (the pooled moving rates' signs mixed) and then, primitive by
    primitive, a stop (that primitive's moving and still rates mixed) is a candidate; the most
    accurate one with accuracy `MIN_ACCURACY` or more is the cut (the first of equals).

    >>> x = np.linspace(-1.0, 1.0, 10)[:, None]
    >>> best_motion_cut(x, x.copy(), np.zeros(10, dtype=int), 1, np.ones(1), least=4)  # x' = x reverses at 0
    AxisCut(axis=0, threshold=0.0, accuracy=1.0)
    """
    best: AxisCut | None = None

    def consider(cut: AxisCut | None) -> None:
        nonlocal best
        if cut is not None and cut.accuracy >= MIN_ACCURACY and (best is None or cut.accuracy > best.accuracy):
            best = cut

    points = np.asarray(points, dtype=np.float64)
    orders = _axis_orders(points)
    # The primitives with enough data for a stop, in order; the same for every component.
    with_data = [of_m for of_m in (primitives == m for m in range(n_primitives)) if of_m.sum() >= least]
    for i in range(points.shape[1]):
        moved = moving(sdot[:, i], float(scale[i]))
        positive = sdot[:, i] > 0
        if moved.sum() >= least and mixed(positive[moved]):
            consider(_best_cut_among(points, orders, moved, positive))
        for of_m in with_data:
            if mixed(moved[of_m]):
                consider(_best_cut_among(points, orders, of_m, moved))
    return best

"""Which axis cuts does a run's own experience support? (beyond the paper; docs/research-log.md, "Cuts that a
run's returns support", and the grid from the returns, `issrl.learner.return_grid`).

The learner issue asks for states that cut where the action or the value differs. This module
reads that off recorded control steps without any learner's partition: every step's return to
the end of its trial (`returns_to_go`, under a learner's rewards per control step) is a target
that does not depend on the states, and a product grid of thresholds on the sensor outputs is
grown one cut at a time (`supported_cuts`), each cut the one that a cross-validation over whole
trials (`FOLDS` folds, trial k in fold k mod `FOLDS`) rates best among those it rates clearly
helpful (mean improvement over the folds at least `MIN_T` standard errors above 0), until none
is or the grid would exceed a number of cells. Two ratings of a cut, on each held-out fold:

- "fit" (the value differs): how much better the mean return of each (cell, primitive) in the
  other folds predicts the held-out fold's returns, as a reduction of their squared error;
- "gain" (the action differs): how much more return the held-out fold's steps saw with the
  primitive that the other folds rate best in each refined cell than with the one they rate best
  in its parent cell, summed over the held-out steps (U-Tree's question, asked of the returns).

Means are shrunk towards the cell's mean by `prior` pseudo-steps, the cell's towards the fold's,
so a primitive tried a few times does not decide a cell.

A grown grid's cuts can then be thinned to those the action needs (`needed_cuts`): each cut is
rated against the grid without it by how much better the refined (cell, primitive) means predict
the held-out returns than each refined cell's mean return plus the coarser cell's primitive
deviations from its own mean. A cut across which the return only shifts, the primitives taken in
the same shares on both sides (the distance to the goal on the soccer task), rates about 0
however large the shift that "fit" rewards. One across which the primitives compare differently
rates above 0, and so does one across which they are taken in other shares, since each refined
cell's mean then holds another mix of them (on the soccer task, near the ball, where forward's
steps gather). Against a model that fits each refined cell's offset to the coarser cell's
(cell, primitive) values instead, which reads the first alone, the ball's size rated far lower on
`paper` starts (docs/research-log.md, "Which of the grid's cuts the action needs").
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["CRITERIA", "MIN_T", "RecordedSteps", "SupportedCut", "grid_cells", "needed_cuts", "returns_to_go",
           "step_returns", "supported_cuts"]

CRITERIA = ("fit", "gain")
"""The ratings of a cut: "fit" (its halves' returns differ) or "gain" (their best primitives do)."""

FOLDS = 10
"""Folds of whole trials in the cross-validation (a trial's steps are never split between folds)."""

MIN_T = 4.0
"""A cut is kept only if its improvement's mean over the folds is this many standard errors above
0. Up to 20 candidates per feature are tried at each round, so the level guards against the best of
many: on the value-only case of `tests/experiments/test_cut_support.py`, whose returns no primitive
changes, "gain" found two cuts when any improvement over 2 folds counted, and still cuts with 2
standard errors over 5 folds. The learner's grid (`issrl.learner.return_grid`) asks for less."""

_QUANTILES = np.linspace(0.0, 1.0, 21)
"""A feature's candidate thresholds are the midpoints between consecutive distinct values among
these quantiles of its recorded outputs (up to 20 per feature)."""


@dataclass(frozen=True)
class RecordedSteps:
    """Control steps of whole trials, oldest first: the sensor output before each step, the
    primitive taken, the trial's index, and the step's return to the end of its trial."""

    points: np.ndarray
    primitives: np.ndarray
    trials: np.ndarray
    returns: np.ndarray


@dataclass(frozen=True)
class SupportedCut:
    """One cut of the grown grid, in the order found: threshold on feature `feature`, the
    cross-validated improvement it brought (`criterion`'s units) and the grid's cells after it."""

    feature: int
    threshold: float
    improvement: float
    cells: int


def returns_to_go(rewards: np.ndarray, ends: np.ndarray, gamma: float, tail: np.ndarray) -> np.ndarray:
    """G_t = r_t + gamma G_(t+1) within a trial; at a trial's last step (`ends`) G = r_t + gamma
    tail_t, where `tail` is what the trial was worth past its end (0 after a termination, the value
    of endless acting after a time limit).

    >>> returns_to_go(np.array([-1.0, 1.0, -1.0]), np.array([False, True, True]), 0.5, np.array([0.0, 0.0, -2.0])).tolist()
    [-0.5, 1.0, -2.0]
    """
    rewards, ends, tail = (np.asarray(x) for x in (rewards, ends, tail))
    if not (rewards.shape == ends.shape == tail.shape) or rewards.ndim != 1:
        raise ValueError(f"rewards, ends and tail must be 1-D of one length, got {rewards.shape}, {ends.shape}, {tail.shape}")
    if len(ends) and not ends[-1]:
        raise ValueError("the last step must end a trial: returns to go need whole trials")
    out = np.empty(len(rewards))
    following = 0.0
    for t in range(len(rewards) - 1, -1, -1):
        following = rewards[t] + gamma * (tail[t] if ends[t] else following)
        out[t] = following
    return out


def step_returns(
    terminated: np.ndarray, success: np.ndarray, ends: np.ndarray, gamma: float, step_cost: float, goal_reward: float,
    failure_reward: float,
) -> np.ndarray:
    """Each step's return to the end of its trial (`returns_to_go`) under rewards per control step
    (`issrl.learner.rewards.TimeRewards`): -`step_cost` every step, plus `goal_reward` on a step that
    terminates with the goal (`success`) and `failure_reward` on one that terminates otherwise; a
    trial cut by the time limit (it `ends` without terminating) is worth endless acting past its
    end, -step_cost / (1 - gamma).

    >>> step_returns(np.array([False, True, False]), np.array([False, True, False]), np.array([False, True, True]),
    ...              0.5, 0.1, 1.0, -1.0).tolist()  # a goal on the second step, then a trial cut at once
    [0.35, 0.9, -0.2]
    """
    terminated, success, ends = (np.asarray(x, dtype=bool) for x in (terminated, success, ends))
    rewards = -step_cost + np.where(terminated, np.where(success, goal_reward, failure_reward), 0.0)
    endless = -step_cost / (1.0 - gamma) if gamma < 1.0 else 0.0
    return returns_to_go(rewards, ends, gamma, np.where(ends & ~terminated, endless, 0.0))


def supported_cuts(
    steps: RecordedSteps, n_primitives: int, max_cells: int, criterion: str = "gain", prior: float = 5.0,
    min_t: float = MIN_T, max_per_feature: int | None = None,
) -> list[SupportedCut]:
    """Grow a product grid of axis cuts on `steps`, best cross-validated cut first (module docstring).

    Each round tries every candidate threshold of every feature (`_QUANTILES`) and keeps, among
    those whose `criterion` improvement is at least `min_t` standard errors above 0 over the folds
    and which keep the grid within `max_cells` cells (and each feature within `max_per_feature`
    cuts, if given), the one whose improvement summed over the folds is largest; the grid's cells
    are the products of every feature's bins (`grid_cells`).
    """
    if criterion not in CRITERIA:
        raise ValueError(f"criterion={criterion!r} is not one of {list(CRITERIA)}")
    if not isinstance(max_cells, int) or max_cells < 1:
        raise ValueError(f"max_cells={max_cells!r} must be a positive integer")
    if not prior >= 0:
        raise ValueError(f"prior={prior!r} must be non-negative")
    if not min_t >= 0:
        raise ValueError(f"min_t={min_t!r} must be non-negative")
    if max_per_feature is not None and (not isinstance(max_per_feature, int) or max_per_feature < 1):
        raise ValueError(f"max_per_feature={max_per_feature!r} must be a positive integer or None")
    points = np.asarray(steps.points, dtype=np.float64)
    if len(points) == 0:
        return []
    folds = np.asarray(steps.trials) % FOLDS
    rate = _Rating(np.asarray(steps.primitives), np.asarray(steps.returns, dtype=np.float64), folds, n_primitives, prior)
    candidates = [_candidates(points[:, k]) for k in range(points.shape[1])]
    cuts: list[list[float]] = [[] for _ in range(points.shape[1])]
    grid = rate.grid(grid_cells(points, cuts), 1)
    found: list[SupportedCut] = []
    while True:
        best: tuple[float, int, float, _Rated] | None = None
        for k, thresholds in enumerate(candidates):
            grown = grid.n_cells // (len(cuts[k]) + 1) * (len(cuts[k]) + 2)
            if grown > max_cells or (max_per_feature is not None and len(cuts[k]) >= max_per_feature):
                continue
            for threshold in thresholds:
                if threshold in cuts[k]:
                    continue
                trial_cuts = [*cuts[:k], sorted([*cuts[k], threshold]), *cuts[k + 1:]]
                refined = rate.grid(grid_cells(points, trial_cuts), grown)
                per_fold = rate(criterion, grid, refined)
                improvement = float(per_fold.sum())
                if not _clearly_positive(per_fold, min_t):
                    continue
                if best is None or improvement > best[0]:
                    best = (improvement, k, float(threshold), refined)
        if best is None:
            return found
        improvement, k, threshold, grid = best
        cuts[k] = sorted([*cuts[k], threshold])
        found.append(SupportedCut(k, threshold, improvement, grid.n_cells))


def needed_cuts(steps: RecordedSteps, cuts: list[SupportedCut], n_primitives: int, min_t: float,
                prior: float = 5.0) -> list[SupportedCut]:
    """`cuts` (of a grid grown on `steps`) less those the action does not need, in their order.

    Each round rates every remaining cut by the grid of the remaining cuts against the same grid
    without it (module docstring): the cross-validated reduction in squared error from each
    refined cell's mean return plus its coarser cell's primitive deviations to the refined (cell,
    primitive) means, in standard errors over the folds. The weakest cut under `min_t` is dropped
    and the rest rated again, until every remaining cut reaches `min_t`.
    """
    if not min_t >= 0:
        raise ValueError(f"min_t={min_t!r} must be non-negative")
    points = np.asarray(steps.points, dtype=np.float64)
    rate = _Rating(np.asarray(steps.primitives), np.asarray(steps.returns, dtype=np.float64),
                   np.asarray(steps.trials) % FOLDS, n_primitives, prior)
    kept = list(cuts)
    while kept:
        by_feature = [sorted(c.threshold for c in kept if c.feature == k) for k in range(points.shape[1])]
        grid = rate.grid(grid_cells(points, by_feature), _n_cells(by_feature))
        ratings = []
        for cut in kept:
            without = [[t for t in thresholds if not (k == cut.feature and t == cut.threshold)]
                       for k, thresholds in enumerate(by_feature)]
            coarser = rate.grid(grid_cells(points, without), _n_cells(without))
            ratings.append(_t_value(rate.beyond_level(coarser, grid)))
        weakest = int(np.argmin(ratings))
        if ratings[weakest] >= min_t:
            break
        kept.pop(weakest)
    return kept


def _n_cells(cuts: list[list[float]]) -> int:
    return int(np.prod([len(thresholds) + 1 for thresholds in cuts]))


def _t_value(per_fold: np.ndarray) -> float:
    """The folds' mean improvement in standard errors (+-inf when the folds agree exactly)."""
    mean = float(per_fold.mean())
    spread = float(per_fold.std(ddof=1)) if len(per_fold) > 1 else 0.0
    if spread == 0.0:
        return float(np.inf) if mean > 0 else float(-np.inf) if mean < 0 else 0.0
    return mean / (spread / np.sqrt(len(per_fold)))


def _clearly_positive(per_fold: np.ndarray, min_t: float) -> bool:
    """Whether the folds' mean improvement is above 0 and at least `min_t` standard errors."""
    return float(per_fold.mean()) > 0.0 and _t_value(per_fold) >= min_t


def _candidates(values: np.ndarray) -> np.ndarray:
    marks = np.unique(np.quantile(values, _QUANTILES, method="lower"))  # recorded values
    return (marks[:-1] + marks[1:]) / 2.0


def grid_cells(points: np.ndarray, cuts: list[list[float]]) -> np.ndarray:
    """Each point's cell of the product grid of `cuts` (one sorted list of thresholds per
    feature): the features' bin indices in mixed radix, the first feature's the most significant.

    >>> grid_cells(np.array([[0.0, 5.0], [2.0, 1.0]]), [[1.0], [2.0, 4.0]]).tolist()  # 2 x 3 cells
    [2, 3]
    """
    index = np.zeros(len(points), dtype=np.int64)
    for k, thresholds in enumerate(cuts):
        index = index * (len(thresholds) + 1) + np.searchsorted(np.asarray(thresholds), points[:, k])
    return index


@dataclass(frozen=True)
class _Rated:
    """A grid as the ratings read it: each step's cell, the (fold, cell, primitive) tables of the
    returns, the values trained on the other folds for each fold, and each held-out fold's squared
    error under them."""

    cells: np.ndarray
    n_cells: int
    tables: tuple[np.ndarray, np.ndarray, np.ndarray]
    trained: list[np.ndarray]
    errors: np.ndarray


class _Rating:
    """The cross-validated ratings of refining a grid (`supported_cuts`), over fixed steps: one
    improvement per fold that holds steps, that fold held out and the others trained on.

    Everything is read from per (fold, cell, primitive) counts, sums and sums of squares of the
    returns, so a candidate costs three passes over the steps whatever the number of folds.
    """

    def __init__(self, primitives: np.ndarray, returns: np.ndarray, folds: np.ndarray, n_primitives: int,
                 prior: float) -> None:
        self.primitives, self.returns, self.n_primitives, self.prior = primitives, returns, n_primitives, prior
        kept, self.folds = np.unique(folds, return_inverse=True)
        self.n_folds = len(kept)

    def grid(self, cells: np.ndarray, n_cells: int) -> _Rated:
        """Read the grid whose cell each step is in is `cells`."""
        m = self.n_primitives
        key = (self.folds * n_cells + cells) * m + self.primitives
        size, shape = self.n_folds * n_cells * m, (self.n_folds, n_cells, m)
        count = np.bincount(key, minlength=size).reshape(shape).astype(np.float64)
        total = np.bincount(key, weights=self.returns, minlength=size).reshape(shape)
        squares = np.bincount(key, weights=self.returns**2, minlength=size).reshape(shape)
        trained = [self.values(count.sum(axis=0) - count[f], total.sum(axis=0) - total[f]) for f in range(self.n_folds)]
        errors = np.array([_squared_error(count[f], total[f], squares[f], trained[f]) for f in range(self.n_folds)])
        return _Rated(cells, n_cells, (count, total, squares), trained, errors)

    def values(self, count: np.ndarray, total: np.ndarray) -> np.ndarray:
        """(cell, primitive) mean returns, shrunk to the cell's mean, the cell's to the mean of all."""
        return _shrunk(total, count, self.prior, self._cell_means(count, total)[:, None])

    def __call__(self, criterion: str, parent: _Rated, refined: _Rated) -> np.ndarray:
        """Per fold, how much `refined` improves on `parent` by `criterion`."""
        if criterion == "fit":
            return parent.errors - refined.errors
        count, total, _ = refined.tables
        up = np.zeros(refined.n_cells, dtype=np.int64)
        up[refined.cells] = parent.cells  # a refined cell lies in one parent cell
        rows = np.arange(refined.n_cells)
        gains = []
        for f in range(self.n_folds):
            tested = self.values(count[f], total[f])
            best_refined = refined.trained[f].argmax(axis=1)
            best_parent = parent.trained[f].argmax(axis=1)[up]
            per_step = tested[rows, best_refined] - tested[rows, best_parent]
            gains.append(float(count[f].sum(axis=1) @ per_step))
        return np.array(gains)


    def beyond_level(self, parent: _Rated, refined: _Rated) -> np.ndarray:
        """Per fold, how much better the refined (cell, primitive) means predict the held-out
        returns than each refined cell's mean plus its parent cell's primitive deviations from
        the parent's mean (all trained on the other folds): what the refinement adds beyond each
        half's level (`needed_cuts`)."""
        up = np.zeros(refined.n_cells, dtype=np.int64)
        up[refined.cells] = parent.cells
        count, total, squares = refined.tables
        parent_count, parent_total, _ = parent.tables
        out = []
        for f in range(self.n_folds):
            level = self._cell_means(count.sum(axis=0) - count[f], total.sum(axis=0) - total[f])
            parent_level = self._cell_means(parent_count.sum(axis=0) - parent_count[f],
                                            parent_total.sum(axis=0) - parent_total[f])
            additive = level[:, None] + (parent.trained[f] - parent_level[:, None])[up]
            out.append(_squared_error(count[f], total[f], squares[f], additive) - refined.errors[f])
        return np.array(out)

    def _cell_means(self, count: np.ndarray, total: np.ndarray) -> np.ndarray:
        """Each cell's mean return, shrunk to the mean of all (as in `values`)."""
        n_all = count.sum()
        overall = float(total.sum() / n_all) if n_all else 0.0
        return _shrunk(total.sum(axis=1), count.sum(axis=1), self.prior, overall)


def _squared_error(count: np.ndarray, total: np.ndarray, squares: np.ndarray, predicted: np.ndarray) -> float:
    """Sum over the steps of (return - predicted value of its cell and primitive) squared."""
    return float(np.sum(squares - 2.0 * predicted * total + count * predicted**2))


def _shrunk(total: np.ndarray, count: np.ndarray, prior: float, towards: Any) -> np.ndarray:
    """(total + prior * towards) / (count + prior); `towards` where there is nothing at all."""
    towards = np.broadcast_to(towards, np.shape(total)).astype(np.float64)
    denominator = count + prior
    return np.divide(total + prior * towards, denominator, out=towards.copy(), where=denominator > 0)

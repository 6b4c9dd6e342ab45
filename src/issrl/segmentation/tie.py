"""Where two primitives' fitted returns tie: the tie split's test (beyond the paper).

In a state, each of two primitives' data carries the mean discounted return from the control
steps it was stored at (`DataStore.step_return_sum`). A least-squares line of those returns on the
scaled sensor output is fitted per primitive, each datum weighted by its visits; where the two
lines tie, the preference between the primitives changes, and the state is divided along
that hyperplane. The division is kept where an F-test finds the two slopes different, against
one slope shared by both with a level each (docs/research-log.md F50, F51, F53).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

__all__ = ["Tie", "fit_tie"]


@dataclass(frozen=True)
class Tie:
    """The difference of two primitives' fitted lines, a's less b's: `direction` @ x + `offset` is
    positive where a's fitted return is the larger (x scaled), and `p` the F-test's p-value."""

    p: float
    direction: np.ndarray
    offset: float

    def beyond(self, points: np.ndarray) -> np.ndarray:
        """Whether each row of `points` (scaled) lies where a's fitted return is the larger.

        >>> Tie(0.01, np.array([2.0]), -2.0).beyond(np.array([[0.5], [1.5]])).tolist()
        [False, True]
        """
        return np.asarray(points) @ self.direction + self.offset > 0


def fit_tie(a: tuple[np.ndarray, np.ndarray, np.ndarray], b: tuple[np.ndarray, np.ndarray, np.ndarray]) -> Tie | None:
    """The tie of primitive a's and b's fitted returns, each given as (points, mean returns,
    visits) of its data; None where the fit leaves no degrees of freedom or no residual, or the
    two slopes are the same.

    The F statistic compares the residuals of the two separate lines with those of one slope
    shared by both (a level each), on dim and n - 2 (dim + 1) degrees of freedom.
    """
    dim = a[0].shape[1]
    fits, rss_full = [], 0.0
    xs, ys, ws = [], [], []
    for x, y, visits in (a, b):
        w = np.sqrt(np.asarray(visits, dtype=np.float64))
        design = np.column_stack([x, np.ones(len(y))])
        coef, *_ = np.linalg.lstsq(design * w[:, None], y * w, rcond=None)
        rss_full += float(np.sum(((design @ coef - y) * w) ** 2))
        fits.append(coef)
        xs.append(x)
        ys.append(y)
        ws.append(w)
    dof = sum(len(y) for y in ys) - 2 * (dim + 1)
    if dof <= 0:
        return None
    shared = np.vstack([np.column_stack([xs[0], np.ones(len(ys[0])), np.zeros(len(ys[0]))]),
                        np.column_stack([xs[1], np.zeros(len(ys[1])), np.ones(len(ys[1]))])])
    y, w = np.concatenate(ys), np.concatenate(ws)
    coef, *_ = np.linalg.lstsq(shared * w[:, None], y * w, rcond=None)
    rss_shared = float(np.sum(((shared @ coef - y) * w) ** 2))
    if rss_full <= 0.0:
        return None
    f_value = max(rss_shared - rss_full, 0.0) / dim / (rss_full / dof)
    difference = fits[0] - fits[1]
    import os
    prune = os.environ.get("ISS_TIE_PRUNE")
    if prune:  # probe: keep only the coefficients whose two slopes differ significantly
        sigma2 = rss_full / dof
        var = np.zeros(dim + 1)
        for x, w in zip(xs, ws):
            design = np.column_stack([x, np.ones(len(x))]) * w[:, None]
            var += np.diag(np.linalg.pinv(design.T @ design))
        z = difference[:dim] / np.sqrt(np.maximum(sigma2 * var[:dim], 1e-300))
        pk = 2 * stats.t.sf(np.abs(z), dof)
        drop = pk > float(prune)
        centre = np.concatenate(xs).mean(axis=0)
        difference = difference.copy()
        difference[dim] += float(difference[:dim][drop] @ centre[drop])
        difference[:dim][drop] = 0.0
        if os.environ.get("ISS_TIE_PRINT"):
            print("tie p", np.round(pk, 4).tolist(), "drop", drop.tolist(), flush=True)
    refit = os.environ.get("ISS_TIE_REFIT")
    if refit:  # probe: backward elimination, the least significant coefficient dropped and both lines refitted
        keep = list(range(dim))
        while keep:
            k = len(keep)
            coefs, var, rss = [], np.zeros(k + 1), 0.0
            for x, y, w in zip(xs, ys, ws):
                design = np.column_stack([x[:, keep], np.ones(len(y))])
                c, *_ = np.linalg.lstsq(design * w[:, None], y * w, rcond=None)
                rss += float(np.sum(((design @ c - y) * w) ** 2))
                var += np.diag(np.linalg.pinv((design * w[:, None]).T @ (design * w[:, None])))
                coefs.append(c)
            rdof = sum(len(y) for y in ys) - 2 * (k + 1)
            diff = coefs[0] - coefs[1]
            z = diff[:k] / np.sqrt(np.maximum(rss / rdof * var[:k], 1e-300))
            pk = 2 * stats.t.sf(np.abs(z), rdof)
            worst = int(np.argmax(pk))
            if pk[worst] <= float(refit):
                break
            keep.pop(worst)
        if not keep:
            return None
        difference = np.zeros(dim + 1)
        difference[keep] = diff[:len(keep)]
        difference[dim] = diff[len(keep)]
        if os.environ.get("ISS_TIE_PRINT"):
            print("tie refit keep", keep, "dir", np.round(difference, 3).tolist(), flush=True)
    if not np.any(difference[:dim]):
        return None
    return Tie(float(stats.f.sf(f_value, dim, dof)), difference[:dim], float(difference[dim]))

"""Where two primitives' fitted returns tie: the tie split's test (beyond the paper).

In a state, each of two primitives' data carries the mean discounted return from the control
steps it was stored at (`DataStore.step_return_sum`). A least-squares line of those returns on the
scaled sensor output is fitted per primitive, each datum weighted by its visits; where the two
lines tie, the preference between the primitives changes, and the state is divided along
that hyperplane. The division is kept where an F-test finds the two slopes different, against
one slope shared by both with a level each (docs/research-log.md F50, F51, F53).

Where two primitives tie is the same under any increasing transform of both primitives' returns,
and a return is seldom linear in the sensor output: on CartPole the pole's lean grows
exponentially, and the steps until it falls go with minus the logarithm of the lean. The lines
are fitted to Manly's exponential transform of the returns, (exp(lam (R - mean R)) - 1) / lam
(lam = 0: the returns themselves), its lam the one whose two lines leave the least residual;
centred at the returns' mean, its log-Jacobian sums to zero over the data, so the least residual
is the greatest Gaussian likelihood (Manly 1976, "Exponential data transformations", The
Statistician 25). The tie's direction keeps features whose two slopes differ at the split's level,
chosen by forward selection (`features_that_differ`; docs/research-log.md F56, F58).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

__all__ = ["Tie", "features_that_differ", "fit_lines", "fit_tie", "manly_lambda", "manly_transform"]

MANLY_SCALES = np.geomspace(0.1, 1000.0, 41)
"""The transform's candidate scales 1 / |lam|, in standard deviations of the returns, each with
both signs of lam, beside lam = 0."""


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


Side = tuple[np.ndarray, np.ndarray, np.ndarray]
"""A primitive's data: (points, mean returns, visits)."""


def manly_transform(returns: np.ndarray, lam: float, centre: float) -> np.ndarray:
    """Manly's exponential transform (exp(lam (R - centre)) - 1) / lam, the returns themselves at
    lam = 0; increasing in R for every lam.

    >>> manly_transform(np.array([0.0, 1.0]), 0.0, 0.5).tolist()
    [0.0, 1.0]
    >>> np.round(manly_transform(np.array([1.0, 2.0]), -1.0, 0.0), 3).tolist()
    [0.632, 0.865]
    """
    if lam == 0.0:
        return np.asarray(returns, dtype=np.float64)
    return np.expm1(lam * (np.asarray(returns, dtype=np.float64) - centre)) / lam


def fit_lines(sides: tuple[Side, Side], features: list[int]) -> tuple[np.ndarray, float, np.ndarray]:
    """A visit-weighted line per primitive on the `features` columns: a's coefficients less b's
    (slopes, then the level), the two lines' residual, and the variances of that difference's
    terms per unit residual variance."""
    coefs, rss, variance = [], 0.0, np.zeros(len(features) + 1)
    for x, y, visits in sides:
        w = np.sqrt(np.asarray(visits, dtype=np.float64))
        design = np.column_stack([x[:, features], np.ones(len(y))]) * w[:, None]
        coef, *_ = np.linalg.lstsq(design, y * w, rcond=None)
        rss += float(np.sum((design @ coef - y * w) ** 2))
        variance += np.diag(np.linalg.pinv(design.T @ design))
        coefs.append(coef)
    return coefs[0] - coefs[1], rss, variance


def manly_lambda(a: Side, b: Side) -> float:
    """The lam of `manly_transform` whose two lines, one per primitive, leave the least residual,
    over +-1 / (`MANLY_SCALES` x the returns' standard deviation) and 0 (0 where the returns do not
    spread or no transform leaves less)."""
    returns = np.concatenate([a[1], b[1]])
    spread = float(np.std(returns))
    if not spread > 0.0:
        return 0.0
    centre = float(returns.mean())
    features = list(range(a[0].shape[1]))
    best, best_rss = 0.0, fit_lines((a, b), features)[1]
    with np.errstate(over="ignore", invalid="ignore"):
        for scale in MANLY_SCALES:
            for lam in (-1.0 / (scale * spread), 1.0 / (scale * spread)):
                ys = (manly_transform(a[1], lam, centre), manly_transform(b[1], lam, centre))
                if not all(np.isfinite(y).all() for y in ys):
                    continue
                rss = fit_lines(((a[0], ys[0], a[2]), (b[0], ys[1], b[2])), features)[1]
                if rss < best_rss:
                    best, best_rss = lam, rss
    return best


def features_that_differ(sides: tuple[Side, Side], level: float) -> tuple[list[int], np.ndarray]:
    """Forward selection: from no feature, the one with which the two lines leave the least
    residual is added while its two slopes differ at `level` (a t-test on their difference); the
    kept features and the last fit's difference (`fit_lines`)."""
    dim = sides[0][0].shape[1]
    n = sum(len(y) for _, y, _ in sides)
    features: list[int] = []
    kept = fit_lines(sides, features)[0]
    while len(features) < dim:
        fits = [(f, *fit_lines(sides, features + [f])) for f in range(dim) if f not in features]
        feature, difference, rss, variance = min(fits, key=lambda fit: fit[2])
        dof = n - 2 * (len(features) + 2)
        if dof <= 0:
            break
        t = difference[-2] / np.sqrt(max(max(rss, 0.0) / dof * variance[-2], np.finfo(float).tiny))
        if 2.0 * stats.t.sf(abs(t), dof) > level:
            break
        features, kept = features + [feature], difference
    return features, kept


def fit_tie(a: Side, b: Side, level: float) -> Tie | None:
    """The tie of primitive a's and b's fitted returns, each given as (points, mean returns,
    visits) of its data, the returns under `manly_transform` at `manly_lambda`; None where the fit
    leaves no degrees of freedom or no residual, or no feature's two slopes differ.

    The F statistic compares the residuals of the two separate lines with those of one slope
    shared by both (a level each), on dim and n - 2 (dim + 1) degrees of freedom. The tie's
    direction keeps the features whose slopes differ at `level` (`features_that_differ`): where
    two features move together in the record, as a cart's and its pole's velocities do while one
    primitive is pushed on, the split between their weights is the fit's noise (research-log F56),
    and the one with which the lines leave the least residual is taken (F58).
    """
    dim = a[0].shape[1]
    lam = manly_lambda(a, b)
    centre = float(np.concatenate([a[1], b[1]]).mean())
    sides = ((a[0], manly_transform(a[1], lam, centre), a[2]),
             (b[0], manly_transform(b[1], lam, centre), b[2]))
    dof = sum(len(y) for _, y, _ in sides) - 2 * (dim + 1)
    if dof <= 0:
        return None
    _, rss_full, _ = fit_lines(sides, list(range(dim)))
    if rss_full <= 0.0:
        return None
    xs = [x for x, _, _ in sides]
    ns = [len(y) for _, y, _ in sides]
    shared = np.vstack([np.column_stack([xs[0], np.ones(ns[0]), np.zeros(ns[0])]),
                        np.column_stack([xs[1], np.zeros(ns[1]), np.ones(ns[1])])])
    y = np.concatenate([y for _, y, _ in sides])
    w = np.sqrt(np.concatenate([np.asarray(v, dtype=np.float64) for _, _, v in sides]))
    coef, *_ = np.linalg.lstsq(shared * w[:, None], y * w, rcond=None)
    rss_shared = float(np.sum(((shared @ coef - y) * w) ** 2))
    f_value = max(rss_shared - rss_full, 0.0) / dim / (rss_full / dof)
    features, difference = features_that_differ(sides, level)
    direction = np.zeros(dim)
    direction[features] = difference[:-1]
    if not np.any(direction):
        return None
    return Tie(float(stats.f.sf(f_value, dim, dof)), direction, float(difference[-1]))

"""Local linear models of the sensor gradient, section 4.2: sdot = A s + b.

For one primitive in one region, the weighted linear regression of the stored gradients on the
stored sensor outputs, its unbiased residual variance (the quantity policy A thresholds), and its
prediction of the gradient at a new sensor output (used by the consistency check and by eq. 2).

Residuals are measured in the data store's weighted norm, so the variance is dimensionless and one
threshold serves every feature. Regression weights are the data's observation counts, normalised
to sum to the number of data, so that for equal counts the estimator is the textbook one:

    sigma^2 = sum_i w_i |sdot_i - (A s_i + b)|_W^2 / (D (n - p)),

with n data, p = rank of the design [s, 1] (dim + 1 when the data span the space) and D the number
of gradient components: the mean over components of each component's unbiased variance.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["LocalModel", "fit_local_model"]


@dataclass(frozen=True)
class LocalModel:
    """A fitted model sdot = A s + b.

    Attributes:
        coef: A, shape (dim, dim): coef[k, l] is d sdot_k / d s_l.
        intercept: b, shape (dim,).
        residual_variance: unbiased residual variance in weighted units (see module docstring).
        n_data: number of data fitted.
    """

    coef: np.ndarray
    intercept: np.ndarray
    residual_variance: float
    n_data: int

    def predict(self, s: np.ndarray) -> np.ndarray:
        """Predicted gradient at sensor output(s) s, shape (dim,) or (n, dim)."""
        return np.asarray(s) @ self.coef.T + self.intercept


def fit_local_model(
    s: np.ndarray, sdot: np.ndarray, weights: np.ndarray, counts: np.ndarray | None = None
) -> LocalModel | None:
    """Weighted least squares of sdot on s, or None if there are too few data.

    Args:
        s: sensor outputs, shape (n, dim).
        sdot: gradients, shape (n, dim).
        weights: the norm's per-feature weights, shape (dim,).
        counts: per-datum regression weights (observation counts); None for equal weights.

    Returns:
        The model, or None when n <= dim + 1 (the unbiased variance needs n > p).
    """
    s = np.asarray(s, dtype=np.float64)
    sdot = np.asarray(sdot, dtype=np.float64)
    n, dim = s.shape
    if n <= dim + 1:
        return None
    w = np.ones(n) if counts is None else np.asarray(counts, dtype=np.float64)
    w = w * (n / w.sum())
    design = np.hstack([s, np.ones((n, 1))])
    root_w = np.sqrt(w)[:, None]
    solution, _, rank, _ = np.linalg.lstsq(design * root_w, sdot * root_w, rcond=None)
    residual = (sdot - design @ solution) * weights
    dof = n - rank
    variance = float(np.sum(w[:, None] * residual**2) / (dim * dof))
    return LocalModel(solution[:dim].T.copy(), solution[dim].copy(), variance, n)

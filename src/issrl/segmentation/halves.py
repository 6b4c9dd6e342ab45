"""Whether the two halves of a candidate split differ enough to keep it (policy B and the value split).

Pure tests on what the data of each half saw, used by `issrl.segmentation.segmentation`:

- `goal_shares_differ`: our reading of policy B (4.2): the halves' goal shares differ by a gap;
- `returns_differ`: beyond the paper (the value split, after McCallum's U-Tree), a two-sample
  Kolmogorov-Smirnov test on the returns that followed one primitive in each half.
"""

from __future__ import annotations

import warnings

import numpy as np
from scipy.stats import ks_2samp

__all__ = ["goal_shares_differ", "returns_differ"]

import os
_EXACT = bool(os.environ.get("ISS_EXACT"))

Outcomes = list[list[int]]
"""[[goals, others] of the first half, [goals, others] of the second]."""


def goal_shares_differ(table: Outcomes, gap: float) -> bool:
    """The halves' goal shares g / (g + o) differ by at least `gap`.

    >>> goal_shares_differ([[1, 9], [5, 5]], gap=0.3), goal_shares_differ([[1, 9], [3, 7]], gap=0.3)
    (True, False)
    """
    share = [g / max(1, g + o) for g, o in table]
    return abs(share[0] - share[1]) >= gap


def returns_differ(first: np.ndarray, second: np.ndarray, p: float) -> bool:
    """A two-sample Kolmogorov-Smirnov test on the two halves' returns gives a p-value <= `p`
    (scipy's exact p-value where it can compute one, else its asymptotic one, without a warning)."""
    if _EXACT:  # PROBE: returns equal but for rounding do not differ
        both = np.concatenate([first, second])
        if np.ptp(both) <= 1e-9 * (1.0 + float(np.abs(both).max())):
            return False
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="ks_2samp: Exact calculation unsuccessful", category=RuntimeWarning)
        return bool(ks_2samp(first, second).pvalue <= p)

"""Whether the two halves of a candidate split differ enough to keep it (policy B and beyond).

Pure tests on what the data of each half saw, used by `issrl.segmentation.segmentation`:

- `goal_shares_differ`: our reading of policy B (4.2): the halves' goal shares differ by a gap;
- `goal_counts_differ`: beyond the paper, Fisher's exact test on the halves' goal counts, so a
  rare goal that is significantly more frequent on one side still splits;
- `returns_differ`: beyond the paper (the value split, after McCallum's U-Tree), a two-sample
  Kolmogorov-Smirnov test on the returns that followed one primitive in each half;
- `best_primitives_differ`: beyond the paper (the action split), the halves prefer different
  primitives, each significantly.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from scipy.stats import fisher_exact, ks_2samp

__all__ = ["best_primitives_differ", "goal_counts_differ", "goal_shares_differ", "returns_differ"]

Outcomes = list[list[int]]
"""[[goals, others] of the first half, [goals, others] of the second]."""


def goal_shares_differ(table: Outcomes, gap: float) -> bool:
    """The halves' goal shares g / (g + o) differ by at least `gap`.

    >>> goal_shares_differ([[1, 9], [5, 5]], gap=0.3), goal_shares_differ([[1, 9], [3, 7]], gap=0.3)
    (True, False)
    """
    share = [g / max(1, g + o) for g, o in table]
    return abs(share[0] - share[1]) >= gap


def goal_counts_differ(table: Outcomes, p: float) -> bool:
    """Fisher's exact test on the 2 x 2 table of goals and others gives a p-value <= `p`."""
    return bool(fisher_exact(table)[1] <= p)


def returns_differ(first: np.ndarray, second: np.ndarray, p: float) -> bool:
    """A two-sample Kolmogorov-Smirnov test on the two halves' returns gives a p-value <= `p`."""
    return bool(ks_2samp(first, second).pvalue <= p)


def best_primitives_differ(halves: tuple[Mapping[int, np.ndarray], Mapping[int, np.ndarray]], p: float) -> bool:
    """Each half's best primitive (highest mean return) differs from the other's, and in each half
    its best beats the other half's best by `returns_differ`.

    Args:
        halves: per half, the returns of each primitive with enough of them there.
    """
    if any(len(returns) < 2 for returns in halves):
        return False
    best = [max(returns, key=lambda m: float(np.mean(returns[m]))) for returns in halves]
    if best[0] == best[1]:
        return False
    for returns, mine, theirs in ((halves[0], best[0], best[1]), (halves[1], best[1], best[0])):
        if theirs not in returns or not returns_differ(returns[mine], returns[theirs], p):
            return False
    return True

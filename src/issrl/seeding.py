"""One seed a run, one reset seed a trial: every learner of a comparison meets the same starts.

`trial_seed(seed, trial)` is the environment's reset seed for trial `trial` of a run seeded with
`seed`. The paper's learner and every baseline draw their starts from it, so on the same run seed
they face the same sequence of start positions, and a resumed run starts its trials alike.
"""

from __future__ import annotations

import numpy as np

__all__ = ["trial_seed"]


def trial_seed(seed: int, trial: int) -> int:
    """The reset seed of trial `trial` (0-based) in a run seeded with `seed`.

    >>> trial_seed(0, 0) == trial_seed(0, 0) != trial_seed(0, 1)
    True
    """
    return int(np.random.SeedSequence([seed, trial]).generate_state(1)[0])

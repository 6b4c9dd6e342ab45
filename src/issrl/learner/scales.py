"""Thresholds that follow the data: the merge radius and policy A's variance threshold (4.1, 4.2).

The paper gives its thresholds in the units of its robot's image features. A task with other
units (MountainCar's velocity moves by 0.001 a step) needs others: with the soccer task's values
the merge rule swallows whole trajectories into one datum and policy A never splits. Left unset
(`SegmentationConfig(eps=None, variance_threshold=None)`, the default), both are read from the first trial, in the
weighted norm of section 4.1:

    eps                = EPS_STEPS x median |s' - s|_W over the trial's steps that moved,
    variance_threshold = (GRADIENT_SHARE x median |sdot|_W)^2,  sdot = (s' - s) / dt_s,

so that a datum stands for a couple of control steps and a local model splits when its residual
is a tenth of a typical gradient. Until they are known (the first trial) nothing merges and
nothing splits by prediction.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import os
_EXT = float(os.environ.get("ISS_EXT", "0"))

__all__ = ["EPS_STEPS", "GRADIENT_SHARE", "Scales", "scales_from_steps"]

EPS_STEPS = 2.0
"""The merge radius in median step lengths (MountainCar's tuned 0.02 is about two of its steps)."""

GRADIENT_SHARE = 0.1
"""Policy A's residual standard deviation threshold as a share of the median gradient length."""


@dataclass(frozen=True)
class Scales:
    """The merge radius and policy A's variance threshold in use (weighted units)."""

    eps: float
    variance_threshold: float


def scales_from_steps(steps: np.ndarray, weights: np.ndarray, dt_s: float) -> Scales | None:
    """The data-scaled thresholds from control steps s' - s (rows); None if none of them moved.

    >>> found = scales_from_steps(np.array([[0.1, 0.0], [0.0, 0.3], [0.0, 0.0], [0.2, 0.0]]), np.ones(2), dt_s=0.5)
    >>> round(found.eps, 12), round(found.variance_threshold, 12)  # median moved step 0.2: 2 x 0.2, (0.1 x 0.4)^2
    (0.4, 0.0016)
    """
    lengths = np.linalg.norm(np.asarray(steps, dtype=np.float64) * weights, axis=1)
    moved = lengths[lengths > 0]
    if len(moved) == 0:
        return None
    step = float(np.median(moved))
    eps = EPS_STEPS * step
    if _EXT:
        path = np.vstack([np.zeros(steps.shape[1]), np.cumsum(steps, axis=0)])
        extent = float(np.linalg.norm((path.max(0) - path.min(0)) * weights))
        eps = min(eps, extent / _EXT)
    return Scales(eps=eps, variance_threshold=(GRADIENT_SHARE * step / dt_s) ** 2)

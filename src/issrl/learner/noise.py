"""The sensor noise, read from the data, and the thresholds that allow for it (4.1, 4.2).

The merge rule (4.1) joins data closer than eps, and policy A (4.2) splits a region whose local
model leaves a residual variance above a threshold. Both thresholds are about the signal; on a
noisy sensor, two outputs at one place lie about sqrt(2) sigma_W apart (sigma_W: the noise in the
weighted norm) and a perfect local model still leaves the gradient's noise as residual, so with
fixed thresholds noisy data never merge and every region splits. With `noise_aware`, the learner
estimates the noise of each feature from its first trial and widens both thresholds by it:

    eps'       = sqrt(eps^2 + 2 |sigma / sqrt(n)|_W^2)          n: outputs averaged into a datum's s
    threshold' = threshold + mean_k (w_k sigma_k)^2 f / dt^2     f: `gradients.slope_noise_factor`

The noise is estimated by second differences: along an unbroken run of outputs, s_{t+1} - 2 s_t +
s_{t-1} is the noise (variance 6 sigma^2) plus the motion's curvature, small at a control step; a
median absolute deviation ignores the steps where a primitive changes or the robot bumps. On a
noise-free task the estimate is near 0 and the thresholds stay as they were.
"""

from __future__ import annotations

import math

import numpy as np

from issrl.learner.gradients import slope_noise_factor

__all__ = ["MAD_TO_STD", "noisy_thresholds", "sensor_noise"]

MAD_TO_STD = 1.4826
"""Standard deviation over median absolute deviation for normal noise."""


def sensor_noise(outputs: np.ndarray, unbroken: np.ndarray) -> np.ndarray | None:
    """Per-feature noise standard deviation from consecutive sensor outputs (rows) of one trial.

    Args:
        outputs: (n, d) sensor outputs in order.
        unbroken: (n - 2,) whether outputs t, t + 1, t + 2 belong to one unbroken run (no
            visibility change among them); only those triples count, and for each feature only
            those in which it changed.

    Returns:
        sigma (d,) (0 for a feature with fewer than 10 such triples), or None with fewer than
        10 unbroken triples in all.

    >>> rng = np.random.default_rng(0)
    >>> line = np.linspace(0.0, 1.0, 2001)[:, None] + rng.normal(0.0, 0.01, (2001, 1))
    >>> round(float(sensor_noise(line, np.ones(1999, dtype=bool))[0]), 3)   # the 0.01 put in
    0.01
    """
    outputs = np.asarray(outputs, dtype=np.float64)
    second = outputs[2:] - 2.0 * outputs[1:-1] + outputs[:-2]
    # A feature that holds one value over a triple is no reading (a lost object's placeholder,
    # or a sensor at rest): only moving readings carry the noise.
    read = (outputs[2:] != outputs[1:-1]) | (outputs[1:-1] != outputs[:-2])
    read &= np.asarray(unbroken, dtype=bool)[:, None]
    if np.count_nonzero(read.any(axis=1)) < 10:
        return None
    sigma = np.zeros(outputs.shape[1])
    for k in range(outputs.shape[1]):
        values = second[read[:, k], k]
        if len(values) >= 10:
            sigma[k] = MAD_TO_STD * np.median(np.abs(values - np.median(values))) / math.sqrt(6.0)
    return sigma


def noisy_thresholds(
    eps: float, variance_threshold: float, sigma: np.ndarray, weights: np.ndarray, dt_s: float, window: int
) -> tuple[float, float]:
    """(eps', threshold'): the merge radius and policy A's variance threshold widened by the noise.

    >>> e, v = noisy_thresholds(0.1, 0.2, np.array([0.0, 0.05]), np.array([1.0, 2.0]), dt_s=0.1, window=1)
    >>> round(e, 6), round(v, 6)    # sqrt(0.01 + 2 x 0.1^2); 0.2 + (0 + 0.1^2) / 2 x 2 / 0.01
    (0.173205, 1.2)
    """
    weighted = (np.asarray(weights) * np.asarray(sigma)) ** 2
    averaged = 1 if window == 1 else window + 1
    widened_eps = math.sqrt(eps**2 + 2.0 * float(weighted.sum()) / averaged)
    widened_variance = variance_threshold + float(weighted.mean()) * slope_noise_factor(window) / dt_s**2
    return widened_eps, widened_variance

"""The gradient of a datum (4.1), from one control step or from a window of them.

Section 4.1 stores (m, s, sdot) with sdot the sensor output's rate of change under primitive m.
The paper does not say how sdot is measured; the one-step difference (s' - s) / dt is what its
simulation suggests, and it is what `window = 1` gives. On a noisy sensor it is mostly noise: a
feature noise of standard deviation sigma gives the difference a standard deviation of
sqrt(2) sigma / dt (0.01 of noise at 30 ms: 0.47 per second), and the real robot's 30 ms sampling
makes it worse. With `window = W > 1`, sdot is the least-squares slope of the last W + 1 sensor
outputs of one unbroken run of the same primitive (no visibility change between them), stored at
their mean: the slope's noise is sigma / dt x sqrt(12 / ((W + 1)((W + 1)^2 - 1))), 0.10 sigma / dt
for W = 10 against 1.41 sigma / dt, and the mean's sigma / sqrt(W + 1). A run shorter than W steps
gives no datum.
"""

from __future__ import annotations

import numpy as np

__all__ = ["GradientWindow", "slope_noise_factor"]


def slope_noise_factor(window: int) -> float:
    """Var(slope per step) / sigma^2 for a least-squares slope over `window` + 1 outputs with
    independent noise of variance sigma^2 (2 for the one-step difference).

    >>> slope_noise_factor(1), round(slope_noise_factor(10), 6)   # 12 / (2 x 3); 12 / (11 x 120)
    (2.0, 0.009091)
    """
    points = window + 1
    return 12.0 / (points * (points * points - 1))


class GradientWindow:
    """Turns consecutive control steps into (s, sdot) pairs for the data store.

    Args:
        window: control steps per gradient (1: the one-step difference, stored at s).
        dt_s: seconds per control step (sdot is per second).
    """

    def __init__(self, window: int, dt_s: float) -> None:
        if not isinstance(window, int) or isinstance(window, bool) or window < 1:
            raise ValueError(f"gradient window={window!r} must be a positive integer")
        self.window = window
        self.dt_s = dt_s
        self._primitive = -1
        self._points: list[np.ndarray] = []
        offsets = np.arange(window + 1) - window / 2.0
        # The least-squares slope is a fixed weighting of the window's outputs.
        self._slope_weights = offsets / float(offsets @ offsets) / dt_s

    def reset(self) -> None:
        """Forget the run in progress (a visibility change, or the end of a trial)."""
        self._points = []

    def push(self, primitive: int, s: np.ndarray, s_next: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """One control step from s to s_next under `primitive`; the (position, gradient) of a new
        datum, or None while the run is shorter than the window.

        A step that does not continue the last one (another primitive, or an s that is not the
        last step's s_next, as at a new trial) starts a new run.

        >>> w = GradientWindow(2, dt_s=0.5)
        >>> w.push(0, np.array([0.0]), np.array([1.0])) is None    # one step of two
        True
        >>> w.push(0, np.array([1.0]), np.array([2.5]))            # slope 1.25 a step: 2.5 a second
        (array([1.16666667]), array([2.5]))
        """
        if self.window == 1:
            return s, (s_next - s) / self.dt_s
        points = self._points
        if primitive != self._primitive or not points or not np.array_equal(points[-1], s):
            points.clear()
            points.append(np.array(s, dtype=np.float64))
            self._primitive = primitive
        points.append(np.array(s_next, dtype=np.float64))
        if len(points) > self.window + 1:
            del points[0]
        if len(points) < self.window + 1:
            return None
        stacked = np.stack(points)
        return stacked.mean(axis=0), self._slope_weights @ stacked

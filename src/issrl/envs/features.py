"""The paper's five features from what the camera sees (section 5), as the robot reads them.

From the views of the ball and the goal (geometric, or detected in the camera image): ball x and
size, goal x, size and orientation. A lost object reads position +-L by the side it was last seen
on (memorised here), size 0 and orientation 0 (docs/design.md). The "real robot" noise of section 7
acts here too: missed detections (an object seen is reported lost) and feature noise on what is
seen, clipped to the observation bounds.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from issrl.envs.camera import ObjectView

__all__ = ["FEATURE_NAMES", "FeatureReader", "LOST_POSITION"]

FEATURE_NAMES = ("ball x", "ball size", "goal x", "goal size", "goal orientation")
"""The observation's five features, in order."""

LOST_POSITION = 2.0
"""The constant L of a lost object's position feature: +L if last seen on the right, -L on the left.
Visible positions lie in [-1, 1], so L is well outside the visible range (docs/design.md)."""


class FeatureReader:
    """Turns (ball view, goal view) into the five features, remembering the lost objects' sides.

    Args:
        sensor_noise_std: standard deviation of the noise added to each visible feature.
        missed_detection_prob: chance per object and step that a seen object is reported lost.
        low, high: the observation bounds that noisy features are clipped to.
    """

    def __init__(
        self, sensor_noise_std: float | Sequence[float], missed_detection_prob: float, low: np.ndarray, high: np.ndarray
    ) -> None:
        noise = np.broadcast_to(np.asarray(sensor_noise_std, dtype=np.float64), (5,))
        if not np.all(np.isfinite(noise)) or np.any(noise < 0):
            raise ValueError(f"sensor_noise_std={sensor_noise_std!r} must be finite and non-negative")
        self.sensor_noise_std = tuple(float(s) for s in noise)
        self.missed_detection_prob = missed_detection_prob
        self.low, self.high = low, high
        self.ball_side, self.goal_side = 1.0, 1.0

    def remember_sides(self, ball_side: float, goal_side: float) -> None:
        """Set the memorised sides (+1 right, -1 left), e.g. where the objects lie at a reset."""
        self.ball_side, self.goal_side = ball_side, goal_side

    def read(self, ball: ObjectView, goal: ObjectView, rng: np.random.Generator) -> np.ndarray:
        """The observation (float32) of one step; draws from `rng` only where noise is on."""
        if self.missed_detection_prob > 0.0:
            if ball.visible and rng.random() < self.missed_detection_prob:
                ball = ObjectView(False)
            if goal.visible and rng.random() < self.missed_detection_prob:
                goal = ObjectView(False)
        if ball.visible:
            self.ball_side = 1.0 if ball.x >= 0.0 else -1.0
            ball_feats = [ball.x, ball.size]
        else:
            ball_feats = [self.ball_side * LOST_POSITION, 0.0]
        if goal.visible:
            self.goal_side = 1.0 if goal.x >= 0.0 else -1.0
            goal_feats = [goal.x, goal.size, goal.orientation]
        else:
            goal_feats = [self.goal_side * LOST_POSITION, 0.0, 0.0]
        obs = np.array(ball_feats + goal_feats, dtype=np.float64)
        if any(self.sensor_noise_std):
            visible = np.array([ball.visible] * 2 + [goal.visible] * 3)
            noise = rng.standard_normal(5) * np.asarray(self.sensor_noise_std)
            obs = np.where(visible, np.clip(obs + noise, self.low, self.high), obs)
        return obs.astype(np.float32)

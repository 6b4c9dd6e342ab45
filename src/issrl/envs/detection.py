"""The paper's image features from a camera image: colour detection, then PCA of the pixels (section 5).

The robot of the paper found the ball and the goal by colour and described each by a principal
component analysis of its pixels (Fig. 8: input image, detected image). Here, per object:

1. colour segmentation: a pixel is the ball's if it is orange (red well above green, green well
   above blue, whatever the shading), the goal's if it is blue (blue well above red and green);
2. stray-pixel removal: a pixel stays only if at least `min_neighbours` of its four neighbours
   are of the same colour, and an object needs `min_pixels` pixels to be detected, so a few
   scattered noise pixels never make a detection;
3. features from the pixels' moments: the centroid's horizontal position in [-1, 1] (right
   positive), the size sqrt(pixels / image pixels), and (the goal) the orientation of the
   principal axis of the pixel covariance nearest horizontal (`Camera.crossbar_angle`).

These are the same definitions `Camera.view_ball` / `Camera.view_goal` apply to the objects'
projected outlines, so image features and geometric features agree up to pixelisation, what the
image cuts off at its borders, and the ball hiding part of the goal. An undetected object is an
`ObjectView(visible=False)`; the environment applies the lost-object rule (DESIGN.md section 1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from issrl.envs.camera import LOST, ObjectView, crossbar_angle

__all__ = ["ColourDetector", "Detection"]


@dataclass(frozen=True)
class Detection:
    """The detected objects of one image and their pixel masks (the paper's "detected image")."""

    ball: ObjectView
    goal: ObjectView
    ball_mask: np.ndarray
    goal_mask: np.ndarray

    def detected_image(self) -> np.ndarray:
        """An RGB picture of the masks: ball white, goal grey, the rest black (Fig. 8, right)."""
        image = np.zeros((*self.ball_mask.shape, 3), dtype=np.uint8)
        image[self.goal_mask] = 128
        image[self.ball_mask] = 255
        return image


@dataclass(frozen=True)
class ColourDetector:
    """Colour segmentation and moment features of the ball (orange) and the goal (blue).

    Attributes:
        min_pixels: fewest pixels (after stray-pixel removal) of a detected object.
        min_neighbours: a pixel stays only with this many of its 4 neighbours of its colour.
        min_value: darkest channel maximum (0-255) still counted as coloured.
    """

    min_pixels: int = 4
    min_neighbours: int = 2
    min_value: int = 40

    def __post_init__(self) -> None:
        if self.min_pixels < 1 or not 0 <= self.min_neighbours <= 4 or not 0 <= self.min_value <= 255:
            raise ValueError(
                f"min_pixels={self.min_pixels!r} must be >= 1, min_neighbours={self.min_neighbours!r} in 0..4, "
                f"min_value={self.min_value!r} in 0..255"
            )

    def masks(self, image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Raw colour masks (ball, goal) of an (h, w, 3) uint8 RGB image."""
        if image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8:
            raise ValueError(f"expected an (h, w, 3) uint8 RGB image, got shape {image.shape} dtype {image.dtype}")
        rgb = image.astype(np.int16)
        r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
        # Orange at any shading: r : g : b near 255 : 140 : 0.
        ball = (r >= self.min_value) & (2 * g <= 3 * r // 2 + r // 8) & (4 * g >= r) & (3 * b <= r)
        # Blue: b well above both.
        goal = (b >= self.min_value) & (5 * b >= 7 * g) & (2 * b >= 3 * r)
        return ball, goal

    def clean(self, mask: np.ndarray) -> np.ndarray:
        """The mask without pixels that have fewer than `min_neighbours` same-colour 4-neighbours."""
        if self.min_neighbours == 0:
            return mask
        count = np.zeros(mask.shape, dtype=np.uint8)
        count[1:, :] += mask[:-1, :]
        count[:-1, :] += mask[1:, :]
        count[:, 1:] += mask[:, :-1]
        count[:, :-1] += mask[:, 1:]
        return mask & (count >= self.min_neighbours)

    def detect(self, image: np.ndarray) -> Detection:
        """Both objects' features from one RGB image."""
        ball_raw, goal_raw = self.masks(image)
        ball_mask, goal_mask = self.clean(ball_raw), self.clean(goal_raw)
        return Detection(self._features(ball_mask, with_orientation=False), self._features(goal_mask, True), ball_mask, goal_mask)

    def _features(self, mask: np.ndarray, with_orientation: bool) -> ObjectView:
        rows, cols = np.nonzero(mask)
        n = len(rows)
        if n < self.min_pixels:
            return LOST
        h, w = mask.shape
        u = cols + (0.5 - w / 2.0)
        v_up = (h / 2.0 - 0.5) - rows
        cu = float(u.mean())
        size = min(1.0, math.sqrt(n / (w * h)))
        orientation = 0.0
        if with_orientation:
            du, dv = u - cu, v_up - float(v_up.mean())
            mu20, mu02, mu11 = float(du @ du) / n, float(dv @ dv) / n, float(du @ dv) / n
            orientation = crossbar_angle(mu20, mu02, mu11)
        return ObjectView(True, cu / (w / 2.0), size, orientation)

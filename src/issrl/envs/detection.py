"""The paper's image features from a camera image: colour detection, then PCA of the pixels (section 5).

The robot of the paper found the ball and the goal by colour and described each by a principal
component analysis of its pixels (Fig. 8: input image, detected image). Here, per object:

1. colour segmentation: a pixel is the ball's if it is orange (red well above green, green well
   above blue, whatever the shading), the goal's if it is blue (blue well above red and green);
   the rules are tabulated once into a colour lookup table of 32 levels per channel (as robot
   soccer vision systems do), so classifying an image is one table lookup per pixel;
2. stray-pixel removal: a pixel stays only if at least `min_neighbours` of its four neighbours
   are of the same colour, and an object needs `min_pixels` pixels to be detected, so a few
   scattered noise pixels never make a detection;
3. features from the pixels' moments: the centroid's horizontal position in [-1, 1] (right
   positive), the size sqrt(pixels / image pixels), and (the goal) the orientation of the
   principal axis of the pixel covariance nearest horizontal (`Camera.crossbar_angle`).

These are the same definitions `Camera.view_ball` / `Camera.view_goal` apply to the objects'
projected outlines, so image features and geometric features agree up to pixelisation, what the
image cuts off at its borders, and the ball hiding part of the goal. An undetected object is an
`ObjectView(visible=False)`; the environment applies the lost-object rule (docs/design.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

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

    def classify_colours(self, r: np.ndarray, g: np.ndarray, b: np.ndarray) -> np.ndarray:
        """The colour rules: 1 for orange (the ball), 2 for blue (the goal), 0 otherwise.

        Orange at any shading has r : g : b near 255 : 140 : 0; blue has b well above r and g.
        """
        r, g, b = (np.asarray(c, dtype=np.int32) for c in (r, g, b))
        ball = (r >= self.min_value) & (8 * g <= 13 * r) & (4 * g >= r) & (3 * b <= r)
        goal = (b >= self.min_value) & (5 * b >= 7 * g) & (2 * b >= 3 * r)
        return np.where(ball, 1, np.where(goal, 2, 0)).astype(np.uint8)

    @cached_property
    def _lookup(self) -> np.ndarray:
        """`classify_colours` at the centre of each of the 32 x 32 x 32 colour cells."""
        levels = np.arange(32) * 8 + 4
        r, g, b = np.meshgrid(levels, levels, levels, indexing="ij")
        return self.classify_colours(r, g, b).ravel()

    def masks(self, image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Raw colour masks (ball, goal) of an (h, w, 3) uint8 RGB image."""
        if image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8:
            raise ValueError(f"expected an (h, w, 3) uint8 RGB image, got shape {image.shape} dtype {image.dtype}")
        cells = image >> 3
        index = (cells[..., 0].astype(np.uint16) << 10) | (cells[..., 1].astype(np.uint16) << 5) | cells[..., 2]
        classes = np.take(self._lookup, index)
        return classes == 1, classes == 2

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
        """Size, centroid and principal axis of a mask's pixels, from its row and column sums."""
        weights = mask.astype(np.float32)
        per_column = weights.sum(axis=0)
        n = float(per_column.sum())
        if n < self.min_pixels:
            return LOST
        h, w = mask.shape
        u = np.arange(w, dtype=np.float32) + np.float32(0.5 - w / 2.0)  # right positive
        cu = float(per_column @ u) / n
        size = min(1.0, math.sqrt(n / (w * h)))
        orientation = 0.0
        if with_orientation:
            v_up = np.float32(h / 2.0 - 0.5) - np.arange(h, dtype=np.float32)  # up positive
            per_row = weights.sum(axis=1)
            cv = float(per_row @ v_up) / n
            mu20 = float(per_column @ (u * u)) / n - cu * cu
            mu02 = float(per_row @ (v_up * v_up)) / n - cv * cv
            mu11 = float(v_up @ (weights @ u)) / n - cu * cv
            orientation = crossbar_angle(mu20, mu02, mu11)
        return ObjectView(True, cu / (w / 2.0), size, orientation)

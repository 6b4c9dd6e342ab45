"""The robot camera's RGB image, rendered by vectorised ray casting (section 5, Fig. 8).

The paper's robot saw its field through one TV camera and found the ball and the goal by colour.
This module makes that picture for the simulated field: every pixel's ray (fixed in the robot's
frame, computed once per camera) is intersected with

- the floor (green) and the walls around it (white, `wall_height_m` high; above them a grey
  background),
- the goal face: the coloured area between the posts from the floor to the crossbar (the paper's
  Fig. 3b), a quadrilateral in the image filled by half-plane tests over its bounding box,
- the ball: a sphere, by ray-sphere intersection over its bounding box, shaded by a fixed light,
- the robot's own body: a box under the camera whose top hides what lies right in front of the
  bumper for cameras that can see it (a constant mask, since the body moves with the camera).

Everything is numpy on whole arrays; no per-pixel Python. The image is what `detection` reads.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from issrl.envs.camera import Camera

__all__ = ["FieldGeometry", "CameraRenderer", "FLOOR_RGB", "WALL_RGB", "BACKGROUND_RGB", "GOAL_RGB", "BALL_RGB", "BODY_RGB"]

FLOOR_RGB = (46, 139, 87)
WALL_RGB = (225, 225, 225)
BACKGROUND_RGB = (150, 150, 160)
GOAL_RGB = (60, 110, 235)
BALL_RGB = (255, 140, 0)
BODY_RGB = (40, 40, 40)

_BACKGROUND, _WALL, _FLOOR, _GOAL = range(4)  # _background relies on wall = 1, floor = 2
_PALETTE = np.array([BACKGROUND_RGB, WALL_RGB, FLOOR_RGB, GOAL_RGB], dtype=np.uint8)

_NEXT_CORNER = np.array([1, 2, 3, 0])
"""Each corner's successor along the goal face's outline (four corners)."""

_AMBIENT = 0.35
_LIGHT_CAMERA_FRAME = np.array([0.3, -0.8, -0.5]) / math.sqrt(0.3**2 + 0.8**2 + 0.5**2)
"""Direction towards the light in camera coordinates (x right, y down, z forward): above and
behind the camera, a little to the right."""


@dataclass(frozen=True)
class FieldGeometry:
    """What the camera can see of the field, in world metres (x towards the goal, y left, z up).

    Attributes:
        x_min, x_max, half_width: the walled floor, x_min <= x <= x_max, |y| <= half_width.
        wall_height_m: height of the walls.
        goal_x: the goal line; the goal face spans |y| < mouth_half_width, 0 < z < goal_height_m.
        robot_length_m, robot_width_m, robot_height_m: the robot's body, a box centred under the
            robot's reference point.
    """

    x_min: float
    x_max: float
    half_width: float
    wall_height_m: float
    goal_x: float
    mouth_half_width: float
    goal_height_m: float
    robot_length_m: float
    robot_width_m: float
    robot_height_m: float


class CameraRenderer:
    """Renders `camera`'s view of `field` as an (height_px, width_px, 3) uint8 RGB image."""

    def __init__(self, camera: Camera, field: FieldGeometry) -> None:
        self.camera = camera
        self.field = field
        w, h, f = camera.width_px, camera.height_px, camera.focal_px
        # Pixel centres relative to the image centre (u right, v down). A pixel's ray in camera
        # coordinates is (u / f, v / f, 1); with the camera tilted but not rolled, its direction
        # in the robot's frame is (forward_i, -u_j / f, up_i): forward and up depend on the row only.
        self.u_px = np.arange(w) + 0.5 - w / 2.0
        self.v_px = np.arange(h) + 0.5 - h / 2.0
        self._xi = (self.u_px / f).astype(np.float32)
        yc = self.v_px / f
        cos_t, sin_t = math.cos(math.radians(camera.tilt_deg)), math.sin(math.radians(camera.tilt_deg))
        self._row_forward = cos_t - yc * sin_t
        self._row_up = -sin_t - yc * cos_t
        down = self._row_up < 0.0
        with np.errstate(divide="ignore"):
            # Ray parameter where each row's rays reach the floor (0) and the walls' top height (1).
            self._row_t = np.stack([
                np.where(down, camera.height_m / -self._row_up, np.nan),
                np.where(down, (camera.height_m - field.wall_height_m) / -self._row_up, np.nan),
            ])
        self._row_up_rows = np.isnan(self._row_t)
        self._x_bounds = np.array([field.x_min, field.x_max])[:, None, None]
        self._y_bounds = np.array([-field.half_width, field.half_width])[:, None, None]
        self._body = self._body_mask()
        self._body_visible = bool(self._body.any())

    def _body_mask(self) -> np.ndarray:
        """Pixels whose ray meets the top of the robot's body (fixed under the camera)."""
        field, cam = self.field, self.camera
        down = self._row_up < 0.0
        with np.errstate(divide="ignore"):
            t = np.where(down, (cam.height_m - field.robot_height_m) / -self._row_up, np.inf)
        ahead = cam.forward_offset_m + self._row_forward * t
        left = -self._xi[None, :] * t[:, None]
        in_length = (np.abs(ahead) <= field.robot_length_m / 2.0)[:, None]
        return down[:, None] & in_length & (np.abs(left) <= field.robot_width_m / 2.0)

    def render(self, robot_pose: tuple[float, float, float], ball_xy: tuple[float, float], ball_radius: float) -> np.ndarray:
        """The camera image for a robot pose (x, y, heading) and a ball resting at ball_xy."""
        x, y, heading = robot_pose
        cam = self.camera
        cos_h, sin_h = math.cos(heading), math.sin(heading)
        cam_x, cam_y = x + cam.forward_offset_m * cos_h, y + cam.forward_offset_m * sin_h
        labels = self._background(cam_x, cam_y, cos_h, sin_h)
        self._paint_goal(labels, robot_pose)
        image = np.take(_PALETTE, labels, axis=0)  # far faster than fancy indexing here
        self._paint_ball(image, robot_pose, ball_xy, ball_radius)
        if self._body_visible:
            image[self._body] = BODY_RGB
        return image

    def _inside_columns(self, cam_x: float, cam_y: float, cos_h: float, sin_h: float) -> tuple[np.ndarray, np.ndarray]:
        """Per row, the range [low, high] of xi = u / f whose rays are inside the walled floor
        rectangle: row 0 of each array where the rays reach the floor, row 1 where they reach
        the walls' top height (empty where low > high).

        Along an image row the point cam + t (forward cos + xi sin, forward sin - xi cos) moves
        linearly with xi, so each bound of the rectangle cuts the row at one xi and the inside
        part of a row is one interval, found for all rows at once. A heading exactly along an
        axis is turned by 1e-9 rad, so that no row runs exactly parallel to a wall.
        """
        sin_h = math.copysign(max(abs(sin_h), 1e-9), sin_h)
        cos_h = math.copysign(max(abs(cos_h), 1e-9), cos_h)
        t, reach = self._row_t, self._row_t * self._row_forward
        a_x = (self._x_bounds - cam_x - reach * cos_h) / (t * sin_h)  # (2 bounds, 2 heights, rows)
        a_y = (self._y_bounds - cam_y - reach * sin_h) / (t * -cos_h)
        low = np.maximum(a_x.min(axis=0), a_y.min(axis=0))
        high = np.minimum(a_x.max(axis=0), a_y.max(axis=0))
        # Rows looking up (t is NaN) reach neither the floor nor the walls' top: empty.
        return np.where(self._row_up_rows, np.inf, low).astype(np.float32), high.astype(np.float32)

    def _background(self, cam_x: float, cam_y: float, cos_h: float, sin_h: float) -> np.ndarray:
        """Labels: floor where the ray meets it inside the walls; wall where it is still inside
        the walls at their top's height but not at the floor's; the background elsewhere.

        A ray inside the walls at the floor was inside them at the walls' top height too (it
        descends along a straight line from the camera), so the floor columns are a part of the
        wall-top columns and the label is the number of the two tests passed."""
        xi = self._xi[None, :]
        low, high = self._inside_columns(cam_x, cam_y, cos_h, sin_h)
        labels = ((xi >= low[1][:, None]) & (xi <= high[1][:, None])).view(np.uint8)
        labels += ((xi >= low[0][:, None]) & (xi <= high[0][:, None])).view(np.uint8)
        return labels

    def _box(self, u_low: float, u_high: float, v_low: float, v_high: float) -> tuple[slice, slice] | None:
        """Rows and columns of the pixels whose centres fall in a pixel-offset rectangle."""
        w, h = self.camera.width_px, self.camera.height_px
        c0, c1 = max(0, math.floor(u_low + w / 2.0)), min(w, math.ceil(u_high + w / 2.0) + 1)
        r0, r1 = max(0, math.floor(v_low + h / 2.0)), min(h, math.ceil(v_high + h / 2.0) + 1)
        if c0 >= c1 or r0 >= r1:
            return None
        return slice(r0, r1), slice(c0, c1)

    def _paint_goal(self, labels: np.ndarray, robot_pose: tuple[float, float, float]) -> None:
        """Fill the goal face's projected quadrilateral, row by row (scan conversion).

        The face is convex, so each image row crosses it in one interval, bounded by where the
        row meets the outline's edges; all rows of its bounding box are done at once.
        """
        field = self.field
        outline = self.camera.goal_outline(*robot_pose, field.goal_x, 2.0 * field.mouth_half_width, field.goal_height_m)
        if outline is None:
            return
        us, vs = (np.array(c) for c in outline)
        box = self._box(us.min(), us.max(), vs.min(), vs.max())
        if box is None:
            return
        rows, cols = box
        v = self.v_px[rows][None, :]
        u0, v0 = us[:, None], vs[:, None]
        u1, v1 = us[_NEXT_CORNER][:, None], vs[_NEXT_CORNER][:, None]
        with np.errstate(divide="ignore", invalid="ignore"):
            crossing = u0 + (v - v0) * (u1 - u0) / (v1 - v0)
        meets = ((v - v0) * (v - v1) <= 0.0) & (v0 != v1)
        low = np.where(meets, crossing, np.inf).min(axis=0)[:, None]
        high = np.where(meets, crossing, -np.inf).max(axis=0)[:, None]
        u = self.u_px[cols][None, :]
        labels[rows, cols][(u >= low) & (u <= high)] = _GOAL  # basic slices: a view, painted in place

    def _paint_ball(
        self, image: np.ndarray, robot_pose: tuple[float, float, float], ball_xy: tuple[float, float], radius: float
    ) -> None:
        """Ray-sphere intersection over the ball's bounding box, Lambert-shaded.

        A pixel's ray is d = (a, b, 1) with a = u / f, b = v / f; it meets the sphere of centre c
        where t^2 |d|^2 - 2 t d.c + |c|^2 - r^2 = 0. Every term is a sum of a per-column and a
        per-row part, so the box is computed by broadcasting.
        """
        cam = self.camera
        cx, cy, cz = cam.to_camera_frame(*robot_pose, ball_xy[0], ball_xy[1], radius)
        if cz <= radius:
            return  # the ball reaches behind the camera's plane: not imaged
        f = cam.focal_px
        # The silhouette lies within the cone of half-angle asin(r / |c|) around c.
        distance = math.sqrt(cx * cx + cy * cy + cz * cz)
        spread = math.tan(math.asin(min(1.0, radius / distance)) + 1e-3)
        a0, b0 = cx / cz, cy / cz
        grow = 1.0 + a0 * a0 + b0 * b0
        box = self._box(f * (a0 - spread * grow), f * (a0 + spread * grow), f * (b0 - spread * grow), f * (b0 + spread * grow))
        if box is None:
            return
        rows, cols = box
        a = (self.u_px[cols] / f)[None, :]
        b = (self.v_px[rows] / f)[:, None]
        along = a * cx + b * cy + cz
        ray_sq = a * a + b * b + 1.0
        disc = along * along - ray_sq * (cx * cx + cy * cy + cz * cz - radius * radius)
        hit = disc > 0.0
        if not hit.any():
            return
        t = (along - np.sqrt(np.maximum(disc, 0.0))) / ray_sq
        lx, ly, lz = _LIGHT_CAMERA_FRAME
        lambert = (t * (a * lx + b * ly + lz) - (cx * lx + cy * ly + cz * lz)) / radius
        shade = _AMBIENT + (1.0 - _AMBIENT) * np.clip(lambert[hit], 0.0, 1.0)
        image[rows, cols][hit] = (np.array(BALL_RGB) * shade[:, None]).astype(np.uint8)

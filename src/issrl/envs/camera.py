"""The robot's camera: pinhole projection and the paper's image features (section 5).

The robot of Takahashi, Asada and Hosoda (IROS 1996) sees the world through one TV camera with a
65 degree horizontal field of view, and discriminates five features of the ball and the goal:
their horizontal image positions, their image sizes, and the goal's orientation in the image, all
obtained by a principal component analysis of the objects' pixels. Here the same five features
are computed from the geometry: the ball is a sphere, the goal face is the quadrilateral spanned
by its two posts, and the pixel moments of an object are the area moments of its projected
outline (a filled polygon's moments are exactly those of its pixels in the continuum limit).

Conventions (camera frame): x to the right of the image, y down the image, z along the optical
axis. Normalised image coordinates divide pixels by half the image width, so the horizontal
position of a visible object lies in [-1, 1] and +1 is the right edge of the image.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

__all__ = ["Camera", "ObjectView", "polygon_moments"]


@dataclass(frozen=True)
class ObjectView:
    """What the camera reports of one object.

    Attributes:
        visible: whether the object is detected in the image.
        x: horizontal position of its image centroid, normalised to [-1, 1] (right positive).
        size: square root of its image area as a fraction of the image area, in [0, 1].
        orientation: angle of the principal axis of its image, radians in (-pi/2, pi/2],
            counter-clockwise positive as a person looks at the picture.
    """

    visible: bool
    x: float = 0.0
    size: float = 0.0
    orientation: float = 0.0


LOST = ObjectView(visible=False)


def polygon_moments(xs: list[float], ys: list[float]) -> tuple[float, float, float, float, float, float]:
    """Area, centroid and central second moments of a simple polygon (Green's theorem).

    Args:
        xs, ys: vertex coordinates in order (either winding).

    Returns:
        (area, cx, cy, mu20, mu02, mu11): the unsigned area, the centroid, and the central
        moments per unit area, mu20 = E[(x - cx)^2], mu02 = E[(y - cy)^2], mu11 = E[(x - cx)(y - cy)].
        These are the covariance of the pixel coordinates the paper's PCA works on.

    >>> a, cx, cy, m20, m02, m11 = polygon_moments([0, 2, 2, 0], [0, 0, 1, 1])
    >>> (a, cx, cy, round(m20, 4), round(m02, 4), m11)
    (2.0, 1.0, 0.5, 0.3333, 0.0833, 0.0)
    """
    n = len(xs)
    a2 = sx = sy = sxx = syy = sxy = 0.0
    for i in range(n):
        x0, y0 = xs[i], ys[i]
        x1, y1 = xs[(i + 1) % n], ys[(i + 1) % n]
        c = x0 * y1 - x1 * y0
        a2 += c
        sx += (x0 + x1) * c
        sy += (y0 + y1) * c
        sxx += (x0 * x0 + x0 * x1 + x1 * x1) * c
        syy += (y0 * y0 + y0 * y1 + y1 * y1) * c
        sxy += (x0 * y1 + 2.0 * x0 * y0 + 2.0 * x1 * y1 + x1 * y0) * c
    if a2 == 0.0:
        return 0.0, xs[0], ys[0], 0.0, 0.0, 0.0
    area = a2 / 2.0
    cx = sx / (6.0 * area)
    cy = sy / (6.0 * area)
    mu20 = sxx / (12.0 * area) - cx * cx
    mu02 = syy / (12.0 * area) - cy * cy
    mu11 = sxy / (24.0 * area) - cx * cy
    return abs(area), cx, cy, mu20, mu02, mu11


@dataclass(frozen=True)
class Camera:
    """A pinhole camera mounted on the robot, looking forward and tilted down.

    Attributes:
        hfov_deg: horizontal field of view (the paper's 65 degrees).
        width_px, height_px: image size in pixels.
        height_m: height of the optical centre above the floor.
        tilt_deg: downward tilt of the optical axis from the horizontal.
        forward_offset_m: distance of the camera ahead of the robot's centre.
        near_m: points closer than this along the optical axis are not imaged.
    """

    hfov_deg: float = 65.0
    width_px: int = 160
    height_px: int = 120
    height_m: float = 0.30
    tilt_deg: float = 15.0
    forward_offset_m: float = -0.05
    near_m: float = 0.02

    @cached_property
    def focal_px(self) -> float:
        """Focal length in pixels: half the image width over tan(hfov / 2)."""
        return (self.width_px / 2.0) / math.tan(math.radians(self.hfov_deg) / 2.0)

    @cached_property
    def _tilt_cos_sin(self) -> tuple[float, float]:
        tilt = math.radians(self.tilt_deg)
        return math.cos(tilt), math.sin(tilt)

    def to_camera_frame(
        self, robot_x: float, robot_y: float, robot_heading: float, px: float, py: float, pz: float
    ) -> tuple[float, float, float]:
        """World point (metres) to camera coordinates (x right, y down, z along the optical axis)."""
        return self._points_in_camera_frame(robot_x, robot_y, robot_heading, ((px, py, pz),))[0]

    def _points_in_camera_frame(
        self, robot_x: float, robot_y: float, robot_heading: float, points: tuple[tuple[float, float, float], ...]
    ) -> list[tuple[float, float, float]]:
        cos_h, sin_h = math.cos(robot_heading), math.sin(robot_heading)
        cam_x = robot_x + self.forward_offset_m * cos_h
        cam_y = robot_y + self.forward_offset_m * sin_h
        cos_t, sin_t = self._tilt_cos_sin
        out = []
        for px, py, pz in points:
            dx, dy = px - cam_x, py - cam_y
            forward = dx * cos_h + dy * sin_h
            left = -dx * sin_h + dy * cos_h
            up = pz - self.height_m
            out.append((-left, -forward * sin_t - up * cos_t, forward * cos_t - up * sin_t))
        return out

    def project(self, xc: float, yc: float, zc: float) -> tuple[float, float]:
        """Camera coordinates to pixel offsets (u right, v down) from the image centre."""
        f = self.focal_px
        return f * xc / zc, f * yc / zc

    def view_ball(
        self, robot_x: float, robot_y: float, robot_heading: float, ball_x: float, ball_y: float, radius: float
    ) -> ObjectView:
        """Features of a sphere resting on the floor.

        The ball is detected while its centre is inside the image horizontally and its top is
        above the image's lower edge (a colour detector still finds a ball that is partly cut
        off); lower than that it is hidden by the robot's own body (the paper's Fig. 10, moment 2).
        Its image radius is f r / z, so its size falls monotonically with depth.
        """
        centre, top = self._points_in_camera_frame(
            robot_x, robot_y, robot_heading, ((ball_x, ball_y, radius), (ball_x, ball_y, 2.0 * radius))
        )
        xc, yc, zc = centre
        if zc <= self.near_m or top[2] <= self.near_m:
            return LOST
        u, v = self.project(xc, yc, zc)
        _, v_top = self.project(*top)
        half_w, half_h = self.width_px / 2.0, self.height_px / 2.0
        if abs(u) > half_w or v_top > half_h or v < -half_h:
            return LOST
        radius_px = self.focal_px * radius / zc
        size = min(1.0, radius_px * math.sqrt(math.pi / (self.width_px * self.height_px)))
        return ObjectView(True, u / half_w, size, 0.0)

    def goal_outline(
        self,
        robot_x: float,
        robot_y: float,
        robot_heading: float,
        goal_x: float,
        mouth_width: float,
        goal_height: float,
    ) -> tuple[list[float], list[float]] | None:
        """Pixel outline (u, v lists) of the goal face, or None if part of it is behind the camera.

        The face is the rectangle between the posts at x = goal_x, y = +-mouth_width / 2, from the
        floor to the crossbar, listed left post bottom, left post top, right post top, right post
        bottom (left = +y in world coordinates).
        """
        half = mouth_width / 2.0
        corners = ((goal_x, half, 0.0), (goal_x, half, goal_height), (goal_x, -half, goal_height), (goal_x, -half, 0.0))
        camera_points = self._points_in_camera_frame(robot_x, robot_y, robot_heading, corners)
        if any(zc <= self.near_m for _, _, zc in camera_points):
            return None
        f = self.focal_px
        return [f * xc / zc for xc, _, zc in camera_points], [f * yc / zc for _, yc, zc in camera_points]

    def view_goal(
        self,
        robot_x: float,
        robot_y: float,
        robot_heading: float,
        goal_x: float,
        mouth_width: float,
        goal_height: float,
    ) -> ObjectView:
        """Features of the goal face from the area moments of its projected outline.

        Position is the outline's centroid, size the square root of its area fraction (capped at
        1), orientation the angle of its principal axis, 0.5 atan2(2 mu11, mu20 - mu02) with the
        image's y axis pointing up. Seen head-on the face is a symmetric rectangle and the angle is
        0; seen from one side the near post looks taller and the angle takes that side's sign.
        The goal is detected while its centroid lies inside the image.
        """
        outline = self.goal_outline(robot_x, robot_y, robot_heading, goal_x, mouth_width, goal_height)
        if outline is None:
            return LOST
        us, vs = outline
        ups = [-v for v in vs]
        area, cu, cv_up, mu20, mu02, mu11 = polygon_moments(us, ups)
        half_w, half_h = self.width_px / 2.0, self.height_px / 2.0
        if area <= 0.0 or abs(cu) > half_w or abs(cv_up) > half_h:
            return LOST
        size = min(1.0, math.sqrt(area / (self.width_px * self.height_px)))
        orientation = 0.5 * math.atan2(2.0 * mu11, mu20 - mu02)
        return ObjectView(True, cu / half_w, size, orientation)

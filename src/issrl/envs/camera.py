"""The robot's camera: pinhole projection and the paper's image features (section 5).

The robot of Takahashi, Asada and Hosoda (IROS 1996) sees the world through one TV camera with a
65 degree horizontal field of view, and discriminates five features of the ball and the goal:
their horizontal image positions, their image sizes, and the goal's orientation in the image, all
obtained by a principal component analysis of the objects' pixels. Here the same five features
are computed from the geometry: the ball is a sphere, the goal face is the quadrilateral spanned
by its two posts, and the pixel moments of an object are the area moments of the part of its
projected outline inside the image (a filled polygon's moments are exactly those of its pixels
in the continuum limit), so they match what `camera_image` renders and `detection` reads from it.

Conventions (camera frame): x to the right of the image, y down the image, z along the optical
axis. Normalised image coordinates divide pixels by half the image width, so the horizontal
position of a visible object lies in [-1, 1] and +1 is the right edge of the image.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

__all__ = ["Camera", "ObjectView", "clip_to_image", "crossbar_angle", "polygon_moments"]

_CIRCLE_VERTICES = 32
"""Vertices of the polygon standing in for a ball's image where the image border cuts it."""
_POLYGON_SCALE = math.sqrt(math.pi / (_CIRCLE_VERTICES / 2.0 * math.sin(2.0 * math.pi / _CIRCLE_VERTICES)))
"""Radius factor that gives the polygon the area of its circle."""
_UNIT_CIRCLE = tuple(
    (_POLYGON_SCALE * math.cos(angle), _POLYGON_SCALE * math.sin(angle))
    for angle in (2.0 * math.pi * k / _CIRCLE_VERTICES for k in range(_CIRCLE_VERTICES))
)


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


def crossbar_angle(mu20: float, mu02: float, mu11: float) -> float:
    """The goal's orientation: the angle of the principal axis of its pixels nearest the image's
    x axis, radians in (-pi/4, pi/4], counter-clockwise positive with the image's y axis up.

    A whole goal face is wider than tall, so this is its major axis, 0.5 atan2(2 mu11, mu20 -
    mu02); a sliver cut by the image border is taller than wide, and its major axis would jump
    to about +-pi/2, so the axis perpendicular to it is taken instead: the tilt of the crossbar.

    >>> round(crossbar_angle(4.0, 1.0, 0.5), 4), round(crossbar_angle(1.0, 4.0, 0.5), 4)
    (0.1609, -0.1609)
    """
    angle = 0.5 * math.atan2(2.0 * mu11, mu20 - mu02)
    if angle > math.pi / 4.0:
        return angle - math.pi / 2.0
    if angle <= -math.pi / 4.0:
        return angle + math.pi / 2.0
    return angle


def _disc_cut_by_border(radius: float, half: float, centre: float) -> tuple[float, float]:
    """Area of a disc inside the band |x| <= half when only the border nearer its centre cuts it,
    and the shift of its centroid along x (towards the inside), for a disc of `radius` centred
    at x = `centre`.

    The part beyond the border is a circular segment at distance h = half - |centre| from the
    centre: area r^2 acos(h / r) - h sqrt(r^2 - h^2), centroid (2/3) (r^2 - h^2)^(3/2) / area.

    >>> area, shift = _disc_cut_by_border(1.0, half=1.0, centre=1.0)  # half the disc beyond
    >>> round(area, 6), round(shift, 6)
    (1.570796, -0.424413)
    """
    h = half - abs(centre)
    if h <= -radius:
        return 0.0, 0.0
    whole = math.pi * radius * radius
    segment = radius * radius * math.acos(max(-1.0, min(1.0, h / radius))) - h * math.sqrt(max(0.0, radius * radius - h * h))
    inside = whole - segment
    if inside <= 0.0:
        return 0.0, 0.0
    segment_offset = (2.0 / 3.0) * max(0.0, radius * radius - h * h) ** 1.5 / segment if segment > 0.0 else 0.0
    return inside, -math.copysign(segment * segment_offset / inside, centre)


def clip_to_image(xs: list[float], ys: list[float], half_w: float, half_h: float) -> tuple[list[float], list[float]]:
    """The part of a convex polygon inside the rectangle |x| <= half_w, |y| <= half_h.

    Sutherland-Hodgman clipping against the four borders; an empty list if nothing is inside.

    >>> clip_to_image([0, 4, 4, 0], [0, 0, 1, 1], half_w=2, half_h=2)
    ([0, 2.0, 2.0, 0], [0, 0.0, 1.0, 1])
    """
    points = list(zip(xs, ys))
    for axis, sign, bound in ((0, 1.0, half_w), (0, -1.0, half_w), (1, 1.0, half_h), (1, -1.0, half_h)):
        if not points:
            break
        kept: list[tuple[float, float]] = []
        for i, current in enumerate(points):
            previous = points[i - 1]
            inside_now = sign * current[axis] <= bound
            inside_before = sign * previous[axis] <= bound
            if inside_now != inside_before:
                share = (sign * bound - previous[axis]) / (current[axis] - previous[axis])
                kept.append((previous[0] + share * (current[0] - previous[0]), previous[1] + share * (current[1] - previous[1])))
            if inside_now:
                kept.append(current)
        points = kept
    return [p[0] for p in points], [p[1] for p in points]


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
        min_area_px: an object whose visible image area is smaller is not detected (as a colour
            detector needs a few pixels; `ColourDetector.min_pixels`).
    """

    hfov_deg: float = 65.0
    width_px: int = 160
    height_px: int = 120
    height_m: float = 0.30
    tilt_deg: float = 15.0
    forward_offset_m: float = -0.05
    near_m: float = 0.02
    min_area_px: float = 4.0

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
        """Features of a sphere resting on the floor: the moments of the part of its image disc
        (radius f r / z about the projected centre) that lies inside the image.

        Cut by the image border, the disc's visible part gives a smaller size and a centroid
        pulled inwards, as its pixels would; a ball below the image's lower edge is hidden by the
        robot's own body (the paper's Fig. 10, moment 2). Its size falls monotonically with depth.
        """
        centre, top = self._points_in_camera_frame(
            robot_x, robot_y, robot_heading, ((ball_x, ball_y, radius), (ball_x, ball_y, 2.0 * radius))
        )
        xc, yc, zc = centre
        if zc <= self.near_m or top[2] <= self.near_m:
            return LOST
        u, v = self.project(xc, yc, zc)
        radius_px = self.focal_px * radius / zc
        half_w, half_h = self.width_px / 2.0, self.height_px / 2.0
        cuts_x = (u - radius_px < -half_w) + (u + radius_px > half_w)
        cuts_y = (v - radius_px < -half_h) + (v + radius_px > half_h)
        if cuts_x + cuts_y == 0:
            area, cu = math.pi * radius_px * radius_px, u
        elif cuts_x + cuts_y == 1:  # one border cuts the disc: a circular segment, in closed form
            if cuts_x:
                area, shift = _disc_cut_by_border(radius_px, half=half_w, centre=u)
                cu = u + shift
            else:
                area, cu = _disc_cut_by_border(radius_px, half=half_h, centre=v)[0], u
        else:  # corners, or the disc wider than the image: a polygon, clipped
            xs = [u + radius_px * c for c, _ in _UNIT_CIRCLE]
            ys = [v + radius_px * s for _, s in _UNIT_CIRCLE]
            xs, ys = clip_to_image(xs, ys, half_w, half_h)
            if len(xs) < 3:
                return LOST
            area, cu, _, _, _, _ = polygon_moments(xs, ys)
        if area < self.min_area_px:
            return LOST
        size = min(1.0, math.sqrt(area / (self.width_px * self.height_px)))
        return ObjectView(True, cu / half_w, size, 0.0)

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
        """Features of the goal face from the area moments of the part of its projected outline
        inside the image (what its pixels would give).

        Position is the visible part's centroid, size the square root of its area fraction,
        orientation the angle of its principal axis nearest horizontal (`crossbar_angle`). Seen
        head-on the face is a symmetric rectangle and the angle is 0; seen from one side the near
        post looks taller and the angle takes that side's sign. The goal is detected while at
        least `min_area_px` of it lies inside the image.
        """
        outline = self.goal_outline(robot_x, robot_y, robot_heading, goal_x, mouth_width, goal_height)
        if outline is None:
            return LOST
        half_w, half_h = self.width_px / 2.0, self.height_px / 2.0
        us, vs = outline
        if any(abs(u) > half_w for u in us) or any(abs(v) > half_h for v in vs):
            us, vs = clip_to_image(us, vs, half_w, half_h)
            if len(us) < 3:
                return LOST
        area, cu, cv_up, mu20, mu02, mu11 = polygon_moments(us, [-v for v in vs])
        if area < self.min_area_px:
            return LOST
        size = min(1.0, math.sqrt(area / (self.width_px * self.height_px)))
        return ObjectView(True, cu / half_w, size, crossbar_angle(mu20, mu02, mu11))

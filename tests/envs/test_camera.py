"""Camera geometry and the paper's five image features (section 5)."""

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from issrl.envs.camera import Camera, clip_to_image, polygon_moments

LEVEL = Camera(tilt_deg=0.0, height_m=0.08, forward_offset_m=0.0)
"""A camera level with the ball's centre, so a bearing on the floor is an angle in the image."""


def ball_at(camera: Camera, bearing_deg: float, distance: float = 1.5, radius: float = 0.08):
    """View of a ball at a bearing from the camera's optical centre (left positive)."""
    b = math.radians(bearing_deg)
    cx = camera.forward_offset_m
    return camera.view_ball(0.0, 0.0, 0.0, cx + distance * math.cos(b), distance * math.sin(b), radius)


def test_polygon_moments_of_a_unit_square_by_hand():
    # A 1 x 1 square: area 1, centroid (0.5, 0.5), variance 1/12 on each axis, no covariance.
    area, cx, cy, mu20, mu02, mu11 = polygon_moments([0, 1, 1, 0], [0, 0, 1, 1])
    assert (area, cx, cy) == (1.0, 0.5, 0.5)
    assert mu20 == pytest.approx(1 / 12) and mu02 == pytest.approx(1 / 12)
    assert mu11 == pytest.approx(0.0)


def test_polygon_moments_ignore_winding():
    clockwise = polygon_moments([0, 0, 2, 2], [0, 1, 1, 0])
    counter = polygon_moments([0, 2, 2, 0], [0, 0, 1, 1])
    assert clockwise == pytest.approx(counter)


def test_ball_straight_ahead_is_at_x_zero():
    view = ball_at(Camera(), 0.0)
    assert view.visible and view.x == pytest.approx(0.0, abs=1e-12)


def test_field_of_view_edge_cuts_the_ball_then_loses_it():
    # The 65 degree field of view ends at +-32.5 degrees; a ball 0.08 m across at 1.5 m spans
    # about 3 degrees. Inside, it is whole; on the edge, cut (smaller, centroid inside); beyond, lost.
    inside, on_edge = ball_at(LEVEL, -29.0), ball_at(LEVEL, -32.5)
    assert inside.visible and 0.85 < inside.x < 0.95
    assert on_edge.visible and 0.95 < on_edge.x <= 1.0 and on_edge.size < inside.size
    assert not ball_at(LEVEL, -36.0).visible
    left_edge = ball_at(LEVEL, 32.5)
    assert left_edge.visible and -1.0 <= left_edge.x < -0.95
    assert not ball_at(LEVEL, 36.0).visible


def test_clipping_keeps_the_part_inside_the_image_by_hand():
    # A 4 x 2 rectangle centred on the right border of a 4 x 4 image keeps its left half.
    xs, ys = clip_to_image([0.0, 4.0, 4.0, 0.0], [-1.0, -1.0, 1.0, 1.0], half_w=2.0, half_h=2.0)
    area, cx, cy, *_ = polygon_moments(xs, ys)
    assert (area, cx, cy) == pytest.approx((4.0, 1.0, 0.0))
    assert clip_to_image([3.0, 4.0, 4.0], [0.0, 0.0, 1.0], half_w=2.0, half_h=2.0) == ([], [])


def test_goal_partly_out_of_view_gives_the_moments_of_its_visible_part():
    camera = Camera()
    whole = camera.view_goal(1.5, 0.0, 0.0, 3.5, 0.9, 0.4)
    turned = camera.view_goal(1.5, 0.0, math.radians(40.0), 3.5, 0.9, 0.4)  # goal cut by the right border
    assert whole.visible and turned.visible
    assert turned.size < whole.size and 0.85 < turned.x <= 1.0
    assert abs(turned.orientation) <= math.pi / 4  # the crossbar's tilt, not the sliver's long axis
    assert not camera.view_goal(1.5, 0.0, math.radians(50.0), 3.5, 0.9, 0.4).visible


def test_right_of_the_robot_is_positive_image_x():
    assert ball_at(Camera(), -20.0).x > 0.0
    assert ball_at(Camera(), 20.0).x < 0.0


def test_ball_size_falls_monotonically_with_distance():
    sizes = [ball_at(Camera(), 0.0, distance=d).size for d in (0.5, 0.8, 1.2, 2.0, 3.0, 4.0)]
    assert all(a > b for a, b in zip(sizes, sizes[1:]))


def test_a_ball_below_the_image_is_hidden_and_one_cut_by_the_lower_edge_is_seen_smaller():
    camera = Camera()
    assert not ball_at(camera, 0.0, distance=0.05).visible
    cut, whole = ball_at(camera, 0.0, distance=0.15), ball_at(camera, 0.0, distance=0.6)
    assert cut.visible and whole.visible and cut.size < ball_at(camera, 0.0, distance=0.3).size


def test_goal_size_falls_with_distance():
    camera = Camera()
    sizes = [camera.view_goal(3.5 - d, 0.0, 0.0, 3.5, 0.9, 0.4).size for d in (0.8, 1.5, 2.5, 3.2)]
    assert all(a > b for a, b in zip(sizes, sizes[1:]))


def test_goal_orientation_is_zero_head_on_and_changes_sign_across_the_axis():
    camera = Camera()
    head_on = camera.view_goal(1.5, 0.0, 0.0, 3.5, 0.9, 0.4)
    assert head_on.visible and head_on.orientation == pytest.approx(0.0, abs=1e-9)
    # Same distance, robot turned to face the goal centre from each side of its axis.
    for y in (0.3, 0.8):
        heading = math.atan2(-y, 2.0)
        from_left = camera.view_goal(1.5, y, heading, 3.5, 0.9, 0.4)
        from_right = camera.view_goal(1.5, -y, -heading, 3.5, 0.9, 0.4)
        assert from_left.orientation > 0.0 > from_right.orientation
        assert from_left.orientation == pytest.approx(-from_right.orientation)


def test_goal_behind_the_camera_is_lost():
    assert not Camera().view_goal(2.0, 0.0, math.pi, 3.5, 0.9, 0.4).visible


@given(
    x=st.floats(0.2, 3.3),
    y=st.floats(-1.1, 1.1),
    heading=st.floats(-math.pi, math.pi),
    bx=st.floats(0.1, 3.4),
    by=st.floats(-1.2, 1.2),
)
def test_visible_features_stay_inside_their_bounds(x, y, heading, bx, by):
    camera = Camera()
    ball = camera.view_ball(x, y, heading, bx, by, 0.08)
    goal = camera.view_goal(x, y, heading, 3.5, 0.9, 0.4)
    for view in (ball, goal):
        if view.visible:
            assert -1.0 <= view.x <= 1.0
            assert 0.0 < view.size <= 1.0
            assert -math.pi / 2 <= view.orientation <= math.pi / 2


@given(u=st.floats(-120.0, 120.0), v=st.floats(-90.0, 90.0), radius=st.floats(1.0, 50.0))
def test_a_disc_cut_by_the_image_border_has_the_moments_of_its_clipped_polygon(u, v, radius):
    """The closed-form circular segment (one border) and polygon clipping (corners) against a
    finely clipped 720-gon: area and horizontal centroid of the visible part."""
    camera = Camera()
    half_w, half_h = camera.width_px / 2.0, camera.height_px / 2.0
    xs = [u + radius * math.cos(2 * math.pi * k / 720) for k in range(720)]
    ys = [v + radius * math.sin(2 * math.pi * k / 720) for k in range(720)]
    cx, cy = clip_to_image(xs, ys, half_w, half_h)
    area, centroid_u = polygon_moments(cx, cy)[:2] if len(cx) >= 3 else (0.0, 0.0)
    # Place a ball so that its image disc is exactly (u, v, radius): invert the pinhole model.
    depth = 1.0
    f = camera.focal_px
    view = _view_of_disc(camera, u / f * depth, v / f * depth, depth, radius / f * depth)
    if area < camera.min_area_px * 0.98:
        return
    if area > camera.min_area_px * 1.02:
        assert view.visible
        assert view.size**2 * camera.width_px * camera.height_px == pytest.approx(area, rel=0.01, abs=0.5)
        assert view.x * half_w == pytest.approx(centroid_u, abs=0.05 * radius + 0.05)


def _view_of_disc(camera: Camera, xc: float, yc: float, zc: float, r: float):
    """`view_ball` for a ball whose centre sits at camera coordinates (xc, yc, zc)."""
    from unittest import mock

    top = (xc, yc - r, zc)
    with mock.patch.object(Camera, "_points_in_camera_frame", return_value=[(xc, yc, zc), top]):
        return camera.view_ball(0.0, 0.0, 0.0, 0.0, 0.0, r)

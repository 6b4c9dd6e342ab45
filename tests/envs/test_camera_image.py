"""Camera images (ray casting) and the features read from them (colour detection, PCA), section 5."""

import math

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from issrl.envs.camera import Camera
from issrl.envs.camera_image import BALL_RGB, FLOOR_RGB, GOAL_RGB, WALL_RGB
from issrl.envs.detection import ColourDetector
from issrl.envs.soccer import LOST_POSITION, SoccerShootEnv


@pytest.fixture
def env():
    env = SoccerShootEnv(observation_mode="image")
    env.reset(seed=0)
    return env


def image_features(env, robot_pose, ball_position):
    env.set_state(robot_pose, ball_position)
    return env.detector.detect(env.camera_image(noise=False))


def reference_background(env: SoccerShootEnv, robot_pose) -> np.ndarray:
    """Floor / wall / background labels by a plain per-ray computation (no row intervals)."""
    cam = env.camera
    x, y, heading = robot_pose
    w, h, f = cam.width_px, cam.height_px, cam.focal_px
    u = np.arange(w) + 0.5 - w / 2
    v = np.arange(h) + 0.5 - h / 2
    xc, yc = np.meshgrid(u / f, v / f)
    tilt = math.radians(cam.tilt_deg)
    forward = math.cos(tilt) - yc * math.sin(tilt)
    left = -xc
    up = -math.sin(tilt) - yc * math.cos(tilt)
    dx = forward * math.cos(heading) - left * math.sin(heading)
    dy = forward * math.sin(heading) + left * math.cos(heading)
    cx, cy = x + cam.forward_offset_m * math.cos(heading), y + cam.forward_offset_m * math.sin(heading)
    x_max, half_w = env.field_length_m + env.behind_goal_m, env.field_width_m / 2
    with np.errstate(divide="ignore", invalid="ignore"):
        tx = np.where(dx > 0, (x_max - cx) / dx, (0.0 - cx) / dx)
        ty = np.where(dy > 0, (half_w - cy) / dy, (-half_w - cy) / dy)
        t_floor = np.where(up < 0, cam.height_m / -up, np.inf)
    t_exit = np.fmin(np.abs(tx), np.abs(ty))
    floor = t_floor <= t_exit
    wall = ~floor & (cam.height_m + t_exit * up < env.wall_height_m)
    return np.where(floor, 2, np.where(wall, 1, 0))


@pytest.mark.parametrize(
    "pose", [(1.0, 0.0, 0.0), (0.3, 1.1, -0.7), (3.2, -1.0, 2.5), (2.0, 0.4, math.pi), (3.9, 1.25, 1.5)]
)
def test_floor_and_walls_match_a_per_ray_reference(env, pose):
    env.set_state(pose, (0.0, -5.0))  # ball far outside the field
    labels = env.renderer._background(
        pose[0] + env.camera.forward_offset_m * math.cos(pose[2]),
        pose[1] + env.camera.forward_offset_m * math.sin(pose[2]),
        math.cos(pose[2]), math.sin(pose[2]),
    )
    reference = reference_background(env, pose)
    assert np.mean(labels != reference) < 0.002  # a few pixels exactly on a boundary may differ


def test_a_rendered_scene_shows_floor_walls_goal_and_ball(env):
    env.set_state((1.5, 0.0, 0.0), (2.2, 0.0))
    image = env.camera_image(noise=False)
    assert image.shape == (120, 160, 3) and image.dtype == np.uint8
    colours = {tuple(c) for c in image.reshape(-1, 3)}
    assert {FLOOR_RGB, WALL_RGB, GOAL_RGB} <= colours
    assert any(c[0] > 0 and c[2] == 0 and 0.5 < c[1] / c[0] < 0.6 for c in colours)  # shaded orange
    assert tuple(image[-1, 80]) == FLOOR_RGB and tuple(image[0, 0]) not in (BALL_RGB, GOAL_RGB)


def test_ball_straight_ahead_is_at_x_zero_and_shrinks_with_distance(env):
    sizes = []
    for distance in (0.5, 0.9, 1.4, 2.0):
        ball = image_features(env, (0.5, 0.0, 0.0), (0.5 + distance, 0.0)).ball
        assert ball.visible and abs(ball.x) < 0.01
        sizes.append(ball.size)
    assert all(a > b for a, b in zip(sizes, sizes[1:]))


def test_frontal_goal_has_orientation_near_zero_and_the_sign_flips_across_the_axis(env):
    head_on = image_features(env, (1.5, 0.0, 0.0), (0.2, -1.0)).goal
    assert head_on.visible and abs(head_on.orientation) < 0.01
    for y in (0.5, 0.9):
        heading = math.atan2(-y, 2.0)
        from_left = image_features(env, (1.5, y, heading), (0.2, -1.0)).goal
        from_right = image_features(env, (1.5, -y, -heading), (0.2, -1.0)).goal
        assert from_left.orientation > 0.0 > from_right.orientation


def test_out_of_view_objects_are_lost_with_the_side_they_left_by(env):
    env.set_state((1.0, 0.0, 0.0), (1.8, 0.0))
    # Turn left on the spot (by hand): the ball leaves the image by its right border.
    for heading in np.linspace(0.0, 1.4, 15):
        obs = env.set_state((1.0, 0.0, float(heading)), (1.8, 0.0))
    assert obs[0] == pytest.approx(LOST_POSITION) and obs[1] == 0.0


def test_a_ball_hidden_behind_the_robots_body_is_lost_in_image_mode():
    class TallRobot(SoccerShootEnv):
        robot_height_m = 0.40

    env = TallRobot(observation_mode="image", camera=Camera(height_m=0.5, tilt_deg=40.0, forward_offset_m=-0.12))
    env.reset(seed=0)
    contact = env.robot_length_m / 2 + env.ball_radius_m + 0.005
    obs = env.set_state((1.0, 0.0, 0.0), (1.0 + contact, 0.0))
    assert env.views()[0].visible, "the geometry alone sees the ball inside the image frame"
    assert abs(obs[0]) == pytest.approx(LOST_POSITION) and obs[1] == 0.0, "the body hides it in the image"


def test_image_features_agree_with_geometric_ones_on_random_placements():
    env = SoccerShootEnv(start="anywhere")
    errors = []
    for seed in range(60):
        env.reset(seed=seed)
        ball, goal = env.views()
        seen = env.detector.detect(env.camera_image(noise=False))
        for geometric, detected in ((ball, seen.ball), (goal, seen.goal)):
            if geometric.visible and detected.visible and geometric.size > 0.05:
                errors.append((abs(geometric.x - detected.x), abs(geometric.size - detected.size)))
    errors = np.array(errors)
    assert len(errors) > 30
    assert np.percentile(errors[:, 0], 95) < 0.05 * 2  # 5 % of the position range [-1, 1]
    assert np.percentile(errors[:, 1], 95) < 0.05  # 5 % of the size range [0, 1]


def test_stray_pixels_below_the_detection_threshold_are_ignored():
    detector = ColourDetector()
    rng = np.random.default_rng(0)
    image = np.zeros((120, 160, 3), dtype=np.uint8)
    image[:] = FLOOR_RGB
    rows, cols = rng.integers(120, size=40), rng.integers(160, size=40)
    image[rows, cols] = BALL_RGB
    image[rng.integers(120, size=40), rng.integers(160, size=40)] = GOAL_RGB
    detection = detector.detect(image)
    assert not detection.ball.visible and not detection.goal.visible
    image[50:60, 70:80] = BALL_RGB  # a real blob among the noise is found, centred where it is
    ball = detector.detect(image).ball
    assert ball.visible and abs(ball.x - (-5.0 / 80.0)) < 0.02


@pytest.mark.parametrize("value", [0, 255])
def test_black_or_saturated_images_give_lost_objects_not_errors(value):
    detection = ColourDetector().detect(np.full((120, 160, 3), value, dtype=np.uint8))
    assert not detection.ball.visible and not detection.goal.visible


def test_detector_refuses_what_is_not_an_rgb_image():
    with pytest.raises(ValueError, match=r"shape \(120, 160\)"):
        ColourDetector().detect(np.zeros((120, 160), dtype=np.uint8))
    with pytest.raises(ValueError, match="min_pixels=0"):
        ColourDetector(min_pixels=0)


def test_principal_axis_of_a_tilted_bar_by_hand():
    image = np.zeros((120, 160, 3), dtype=np.uint8)
    for k in range(-30, 31):  # a bar rising to the right at 0.2 rad (image y axis up)
        row, col = 60 - round(k * math.tan(0.2)), 80 + k
        image[row - 1 : row + 2, col] = GOAL_RGB
    goal = ColourDetector().detect(image).goal
    assert goal.visible and goal.orientation == pytest.approx(0.2, abs=0.02)


@pytest.mark.parametrize("mode", ["image", "pixels"])
def test_image_and_pixel_modes_pass_the_environment_checker(mode):
    env = SoccerShootEnv(observation_mode=mode)
    check_env(env, skip_render_check=True)
    obs, _ = env.reset(seed=3)
    assert env.observation_space.contains(obs)
    if mode == "pixels":
        assert obs.shape == (120, 160, 3) and obs.dtype == np.uint8


def test_stray_pixels_option_draws_reproducible_noise():
    images = []
    for _ in range(2):
        env = SoccerShootEnv(observation_mode="pixels", stray_pixels=25)
        images.append(env.reset(seed=7)[0])
    clean = SoccerShootEnv(observation_mode="pixels")
    assert np.array_equal(images[0], images[1])
    assert 0 < np.sum(np.any(images[0] != clean.reset(seed=7)[0], axis=2)) <= 25


def test_rendering_the_camera_view_leaves_a_noisy_run_unchanged():
    runs = []
    for render in (False, True):
        env = SoccerShootEnv(observation_mode="image", render_mode="rgb_array", render_view="camera",
                             stray_pixels=30, sensor_noise_std=0.01, motor_noise_std=0.1)
        obs = [env.reset(seed=5)[0]]
        for action in [0, 1, 2, 0, 3] * 4:
            if render:
                env.render()
            obs.append(env.step(action)[0])
        runs.append(np.array(obs))
    assert np.array_equal(runs[0], runs[1])


def test_camera_render_view_shows_the_image_beside_its_detection():
    env = SoccerShootEnv(render_mode="rgb_array", render_view="camera")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (240, 2 * (2 * 160 + 4), 3)


@pytest.mark.parametrize(
    "kwargs, message",
    [({"observation_mode": "depth"}, "'depth'"), ({"render_view": "top"}, "'top'"), ({"stray_pixels": -1}, "stray_pixels=-1")],
)
def test_bad_image_options_name_the_value(kwargs, message):
    with pytest.raises(ValueError, match=message):
        SoccerShootEnv(**kwargs)

"""The soccer shooting environment: API, physics, sensing, presets, bad input."""

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import issrl
from issrl.envs.camera import Camera
from issrl.envs.car import Primitive
from issrl.envs.soccer import LOST_POSITION, START_PRESETS, SoccerShootEnv


def run_steps(env: gym.Env, seed: int, steps: int) -> list[np.ndarray]:
    """Observations of `steps` steps of a seeded random-action run, resetting at each trial's end."""
    obs, _ = env.reset(seed=seed)
    env.action_space.seed(seed)
    out = [obs]
    for _ in range(steps):
        obs, _, terminated, truncated, _ = env.step(env.action_space.sample())
        out.append(obs)
        if terminated or truncated:
            obs, _ = env.reset()
            out.append(obs)
    return out


def test_check_env_passes_with_warnings_as_errors():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for render_mode in (None, "rgb_array"):
            env = gym.make(issrl.SOCCER_ENV_ID, render_mode=render_mode, disable_env_checker=True)
            check_env(env.unwrapped, skip_render_check=False)


@pytest.mark.parametrize("options", [{"ball_radius": -1}, {"start": "moon"}, {"ballradius": 0.1}])
def test_a_refused_reset_changes_nothing(options):
    # Even as the first call of a freshly made env (gymnasium's passive checker broke on this).
    env = gym.make(issrl.SOCCER_ENV_ID)
    with pytest.raises(ValueError):
        env.reset(seed=5, options=options)
    obs, _ = env.reset(seed=0)
    after = [obs, *(env.step(3)[0] for _ in range(20))]
    fresh = gym.make(issrl.SOCCER_ENV_ID)
    obs, _ = fresh.reset(seed=0)
    np.testing.assert_array_equal(after, [obs, *(fresh.step(3)[0] for _ in range(20))])
    assert env.unwrapped.ball_radius_m == fresh.unwrapped.ball_radius_m
    # Nor is the start generator reseeded: the next unseeded reset draws what it would have.
    with pytest.raises(ValueError):
        env.reset(seed=5, options=options)
    np.testing.assert_array_equal(env.reset()[0], fresh.reset()[0])


def test_registered_on_import_with_a_time_limit(made_env):
    assert made_env.spec.id == issrl.SOCCER_ENV_ID
    assert made_env.spec.max_episode_steps == issrl.SOCCER_MAX_EPISODE_STEPS
    made_env.reset(seed=0)
    truncated = terminated = False
    steps = 0
    while not (terminated or truncated):
        _, _, terminated, truncated, info = made_env.step(int(Primitive.STOP))
        steps += 1
    assert truncated and not terminated and steps == issrl.SOCCER_MAX_EPISODE_STEPS
    assert info["end_reason"] is None and info["elapsed_steps"] == steps


def test_same_seed_same_500_steps_and_different_seeds_differ():
    first = run_steps(gym.make(issrl.SOCCER_ENV_ID), seed=7, steps=500)
    second = run_steps(gym.make(issrl.SOCCER_ENV_ID), seed=7, steps=500)
    other = run_steps(gym.make(issrl.SOCCER_ENV_ID), seed=8, steps=500)
    assert len(first) == len(second)
    assert all(np.array_equal(a, b) for a, b in zip(first, second))
    assert not all(np.array_equal(a, b) for a, b in zip(first, other))


def test_observation_is_the_five_features_in_bounds(env):
    obs, _ = env.reset(seed=3)
    assert obs.shape == (5,) and obs.dtype == np.float32
    assert env.observation_space.contains(obs)


def test_info_carries_ground_truth_not_the_observation(env):
    _, info = env.reset(seed=1)
    for key in ("robot_pose", "robot_speed", "ball_position", "ball_velocity", "ball_radius", "end_reason"):
        assert key in info
    assert len(info["robot_pose"]) == 3


@pytest.mark.parametrize("start", START_PRESETS)
def test_every_preset_starts_with_robot_and_ball_apart(start):
    env = SoccerShootEnv(start=start)
    for seed in range(20):
        _, info = env.reset(seed=seed)
        (x, y, _), (bx, by) = info["robot_pose"], info["ball_position"]
        assert math.hypot(x - bx, y - by) > 0.3
        assert 0.0 < x < env.field_length_m and abs(y) < env.field_width_m / 2


def test_paper_start_has_ball_and_goal_in_view_and_robot_off_the_line():
    env = SoccerShootEnv(start="paper")
    for seed in range(30):
        obs, info = env.reset(seed=seed)
        assert abs(obs[0]) <= 1.0 and abs(obs[2]) <= 1.0, "ball and goal both visible"
        (x, y, _), (bx, by) = info["robot_pose"], info["ball_position"]
        to_ball = math.atan2(by - y, bx - x)
        to_goal = math.atan2(-by, env.field_length_m - bx)
        off_line = abs((to_goal - to_ball + math.pi) % (2 * math.pi) - math.pi)
        assert math.radians(19.9) <= off_line <= math.radians(90.1)


def test_start_option_overrides_the_constructor(env):
    _, info = env.reset(seed=0, options={"start": "easy"})
    assert info["start"] == "easy"


def test_driving_forward_into_the_ball_moves_it_forward(env):
    env.set_state((1.0, 0.0, 0.0), (1.4, 0.0))
    for _ in range(40):
        _, _, terminated, _, info = env.step(int(Primitive.FORWARD))
    assert info["ball_position"][0] > 1.6
    assert abs(info["ball_position"][1]) < 0.05
    assert not terminated


def test_walls_stop_the_robot(env):
    env.set_state((0.5, 0.0, math.pi), (2.0, 0.0))
    for _ in range(90):
        _, _, _, _, info = env.step(int(Primitive.FORWARD))
    assert info["robot_pose"][0] > env.robot_length_m / 2 - 0.02


def test_ball_rolled_into_the_mouth_scores_plus_one(env):
    env.set_state((1.0, 0.0, 0.0), (env.field_length_m - 0.3, 0.0), ball_velocity=(1.5, 0.0))
    for _ in range(60):
        _, reward, terminated, truncated, info = env.step(int(Primitive.STOP))
        if terminated:
            break
    assert terminated and not truncated
    assert reward == 1.0 and info["end_reason"] == "goal"


def test_ball_rolled_over_the_line_beside_a_post_is_out_of_play(env):
    beside = env.mouth_width_m / 2 + 0.25
    env.set_state((1.0, 0.0, 0.0), (env.field_length_m - 0.3, beside), ball_velocity=(1.5, 0.0))
    for _ in range(60):
        _, reward, terminated, _, info = env.step(int(Primitive.STOP))
        if terminated:
            break
    assert terminated and reward == 0.0 and info["end_reason"] == "out_of_play"


def test_ball_hitting_a_post_bounces_off(env):
    post_y = env.mouth_width_m / 2
    env.set_state((1.0, 0.0, 0.0), (env.field_length_m - 0.4, post_y), ball_velocity=(1.5, 0.0))
    for _ in range(15):
        _, _, _, _, info = env.step(int(Primitive.STOP))
    assert info["ball_velocity"][0] < 0.0


def test_step_penalty_is_paid_on_ordinary_steps():
    env = SoccerShootEnv(step_penalty=0.1)
    env.reset(seed=0)
    _, reward, *_ = env.step(int(Primitive.STOP))
    assert reward == pytest.approx(-0.1)


def test_lost_ball_takes_the_side_where_it_was_last_seen(env):
    # Ball seen on the right, then the robot turns left until it leaves the view.
    obs = env.set_state((1.0, 0.0, 0.0), (2.0, -0.5))
    assert 0.0 < obs[0] <= 1.0
    for _ in range(60):
        obs, *_ = env.step(int(Primitive.FORWARD_LEFT))
        if obs[1] == 0.0:
            break
    assert obs[0] == pytest.approx(LOST_POSITION) and obs[1] == 0.0
    env.set_state((1.0, 0.0, 0.0), (2.0, 0.5))
    for _ in range(60):
        obs, *_ = env.step(int(Primitive.FORWARD_RIGHT))
        if obs[1] == 0.0:
            break
    assert obs[0] == pytest.approx(-LOST_POSITION)


def test_ball_at_the_bumper_stays_in_view_with_the_default_camera(env):
    # The default mount sees the top of a ball touching the bumper: pushing is not "ball lost".
    contact = env.robot_length_m / 2 + env.ball_radius_m + 0.005
    obs = env.set_state((1.0, 0.0, 0.0), (1.0 + contact, 0.0))
    assert abs(obs[0]) < 0.01 and obs[1] > 0.3


def test_ball_at_the_bumper_is_occluded_by_the_robot_under_a_high_camera():
    high = SoccerShootEnv(camera=Camera(height_m=0.6, tilt_deg=10.0, forward_offset_m=0.1))
    high.reset(seed=0)
    contact = high.robot_length_m / 2 + high.ball_radius_m + 0.005
    obs = high.set_state((1.0, 0.0, 0.0), (1.0 + contact, 0.0))
    assert abs(obs[0]) == pytest.approx(LOST_POSITION) and obs[1] == 0.0


def test_lost_goal_has_size_and_orientation_zero(env):
    obs = env.set_state((2.0, 0.0, math.pi), (1.0, 0.0))
    assert abs(obs[2]) == pytest.approx(LOST_POSITION)
    assert obs[3] == 0.0 and obs[4] == 0.0


def test_ball_radius_option_changes_the_ball_and_persists():
    env = SoccerShootEnv()
    _, info = env.reset(seed=0, options={"ball_radius": 0.16})
    assert info["ball_radius"] == 0.16
    _, info = env.reset(seed=1)
    assert info["ball_radius"] == 0.16
    assert SoccerShootEnv(ball_radius_m=0.12).reset(seed=0)[1]["ball_radius"] == 0.12


def test_a_bigger_ball_looks_bigger(env):
    small = env.set_state((1.0, 0.0, 0.0), (2.0, 0.0))[1]
    env.reset(seed=0, options={"ball_radius": 0.16})
    big = env.set_state((1.0, 0.0, 0.0), (2.0, 0.0))[1]
    assert big > 1.8 * small


def test_sensor_noise_perturbs_visible_features_reproducibly():
    clean = SoccerShootEnv().reset(seed=4)[0]
    noisy_a = SoccerShootEnv(sensor_noise_std=0.02).reset(seed=4)[0]
    noisy_b = SoccerShootEnv(sensor_noise_std=0.02).reset(seed=4)[0]
    assert np.array_equal(noisy_a, noisy_b)
    assert not np.array_equal(clean, noisy_a)
    assert np.abs(noisy_a - clean).max() < 0.2


def test_missed_detections_report_objects_lost():
    env = SoccerShootEnv(missed_detection_prob=1.0)
    obs, _ = env.reset(seed=0)
    assert abs(obs[0]) == LOST_POSITION and abs(obs[2]) == LOST_POSITION


def test_motor_noise_changes_the_motion():
    def final_pose(noise: float) -> tuple:
        env = SoccerShootEnv(motor_noise_std=noise)
        env.reset(seed=5)
        env.set_state((1.0, 0.0, 0.0), (3.0, 1.0))
        for _ in range(30):
            *_, info = env.step(int(Primitive.FORWARD_LEFT))
        return info["robot_pose"]

    assert final_pose(0.0) != pytest.approx(final_pose(0.3))


def test_actuation_delay_acts_one_step_late():
    env = SoccerShootEnv(actuation_delay=True)
    env.reset(seed=0)
    env.set_state((1.0, 0.0, 0.0), (3.0, 1.0))
    *_, info = env.step(int(Primitive.FORWARD))
    assert info["robot_speed"] == 0.0
    *_, info = env.step(int(Primitive.STOP))
    assert info["robot_speed"] > 0.0


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"ball_radius_m": -0.1}, "ball_radius_m=-0.1"),
        ({"ball_radius_m": float("nan")}, "ball_radius_m=nan"),
        ({"start": "nowhere"}, "'nowhere'"),
        ({"missed_detection_prob": 1.5}, "missed_detection_prob=1.5"),
        ({"sensor_noise_std": [0.1, -1, 0, 0, 0]}, "sensor_noise_std"),
        ({"render_mode": "ascii"}, "'ascii'"),
        ({"physics_substeps": 0}, "physics_substeps=0"),
    ],
)
def test_bad_arguments_name_the_bad_value(kwargs, message):
    with pytest.raises(ValueError, match=message.replace("[", r"\[")):
        SoccerShootEnv(**kwargs)


@pytest.mark.parametrize(
    "options, message",
    [
        ({"ball_radius": -0.2}, "ball_radius=-0.2"),
        ({"ball_radius": float("nan")}, "ball_radius=nan"),
        ({"start": "moon"}, "'moon'"),
        ({"gravity": 1}, "gravity"),
    ],
)
def test_bad_reset_options_name_the_bad_value(env, options, message):
    with pytest.raises(ValueError, match=message):
        env.reset(seed=0, options=options)


def test_step_before_reset_is_an_error():
    with pytest.raises(RuntimeError, match="before reset"):
        SoccerShootEnv().step(0)


@pytest.mark.parametrize("action", [7, -1, 2.5, "forward"])
def test_action_outside_the_space_is_an_error_naming_it(env, action):
    with pytest.raises(ValueError, match=repr(action).replace(".", r"\.")):
        env.step(action)


def test_step_after_a_goal_is_an_error(env):
    env.set_state((1.0, 0.0, 0.0), (env.field_length_m - 0.1, 0.0), ball_velocity=(2.0, 0.0))
    terminated = False
    while not terminated:
        _, _, terminated, _, _ = env.step(int(Primitive.STOP))
    with pytest.raises(RuntimeError, match="goal"):
        env.step(0)


def test_set_state_rejects_nan(env):
    with pytest.raises(ValueError, match="nan"):
        env.set_state((1.0, float("nan"), 0.0), (2.0, 0.0))

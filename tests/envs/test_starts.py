"""Start ranges of the soccer task, and the default preset's calibrated bounds."""

import math

import gymnasium as gym
import numpy as np
import pytest

import issrl
from issrl.envs.starts import MANOEUVRE_STARTS, ManoeuvreStart
from issrl.experiments.calibration import success_rate


def _off_line_deg(info):
    (rx, ry, _), (bx, by) = info["robot_pose"], info["ball_position"]
    to_goal = math.atan2(-by, gym.make(issrl.SOCCER_ENV_ID).unwrapped.field_length_m - bx)
    from_robot = math.atan2(by - ry, bx - rx)
    return abs(math.degrees((from_robot - to_goal + math.pi) % (2 * math.pi) - math.pi))


@pytest.mark.parametrize("name", list(MANOEUVRE_STARTS))
def test_a_preset_draws_within_its_ranges(name):
    start = MANOEUVRE_STARTS[name]
    env = gym.make(issrl.SOCCER_ENV_ID, start=name)
    for seed in range(30):
        obs, info = env.reset(seed=seed)
        if start.in_view:
            assert obs[1] > 0 and obs[3] > 0  # ball and goal sizes: both seen
        (rx, ry, _), (bx, by) = info["robot_pose"], info["ball_position"]
        low, high = start.robot_distance_m
        assert low - 1e-9 <= math.hypot(bx - rx, by - ry) <= high + 1e-9
        assert start.off_line_deg[0] - 1e-6 <= _off_line_deg(info) <= start.off_line_deg[1] + 1e-6


def test_a_range_object_and_its_preset_name_give_the_same_starts():
    by_name, by_range = gym.make(issrl.SOCCER_ENV_ID, start="paper"), gym.make(issrl.SOCCER_ENV_ID)
    for seed in range(5):
        a, _ = by_name.reset(seed=seed)
        b, _ = by_range.reset(seed=seed, options={"start": MANOEUVRE_STARTS["paper"]})
        np.testing.assert_array_equal(a, b)


def test_wide_starts_often_hide_the_objects():
    env = gym.make(issrl.SOCCER_ENV_ID, start="wide")
    both_seen = [bool(obs[1] > 0 and obs[3] > 0) for obs in (env.reset(seed=s)[0] for s in range(40))]
    assert 0 < sum(both_seen) < 30


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [({"off_line_deg": (50.0, 10.0)}, "off_line_deg"), ({"robot_distance_m": (-1.0, 1.0)}, "robot_distance_m"),
     ({"heading_deg": 200.0}, "heading_deg"), ({"off_line_deg": (0.0, 270.0)}, "180")],
)
def test_bad_ranges_are_named(kwargs, message):
    settings = {"off_line_deg": (20.0, 90.0), "robot_distance_m": (0.35, 1.0), "heading_deg": 30.0, **kwargs}
    with pytest.raises(ValueError, match=message):
        ManoeuvreStart(**settings)


def test_unknown_presets_are_named():
    with pytest.raises(ValueError, match="'moon'"):
        gym.make(issrl.SOCCER_ENV_ID, start="moon")


@pytest.mark.slow
def test_the_default_preset_needs_manoeuvres_that_the_features_allow():
    # The calibrated bounds of `paper` (docs/environment.md, "Choosing the paper starts"), on 300 seeded trials:
    # one primitive alone and the random policy do little, the feature-only controller does well.
    assert success_rate("forward", "paper", trials=300).success_rate <= 0.25
    assert success_rate("random", "paper", trials=300).success_rate <= 0.05
    assert success_rate("reactive", "paper", trials=300).success_rate >= 0.8

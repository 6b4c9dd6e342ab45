"""Car kinematics and the seven primitives (section 6, Fig. 3a)."""

import math

import pytest

from issrl.envs.car import CarModel, Primitive


def test_seven_primitives_in_the_papers_order():
    assert [p.name for p in Primitive] == [
        "FORWARD", "FORWARD_LEFT", "FORWARD_RIGHT", "BACKWARD", "BACKWARD_LEFT", "BACKWARD_RIGHT", "STOP",
    ]


def test_commands_have_the_right_signs():
    car = CarModel()
    assert car.command(Primitive.FORWARD) == (car.forward_speed_mps, 0.0)
    assert car.command(Primitive.BACKWARD_LEFT)[0] == -car.backward_speed_mps
    assert car.command(Primitive.FORWARD_LEFT)[1] > 0.0 > car.command(Primitive.FORWARD_RIGHT)[1]
    assert car.command(Primitive.STOP) == (0.0, 0.0)


def test_speed_follows_the_target_under_the_acceleration_limit():
    car = CarModel(acceleration_mps2=2.0)
    assert car.next_speed(0.0, 0.6, 0.1) == pytest.approx(0.2)
    assert car.next_speed(0.5, 0.6, 0.1) == pytest.approx(0.6)
    assert car.next_speed(0.6, -0.3, 0.1) == pytest.approx(0.4)


def test_too_fast_to_turn_the_grip_limit_widens_the_turn():
    car = CarModel(lateral_acceleration_mps2=1.0, steering_deg=40.0, wheelbase_m=0.16)
    steering = math.tan(math.radians(40.0)) / 0.16
    assert car.path_curvature(0.2, steering) == pytest.approx(steering)
    fast = car.path_curvature(1.0, steering)
    assert fast == pytest.approx(1.0) and fast < steering
    assert car.path_curvature(1.0, -steering) == pytest.approx(-1.0)

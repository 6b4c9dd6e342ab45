"""Car-like kinematics of the radio-controlled vehicle, and the paper's seven action primitives.

Section 6 of Takahashi, Asada and Hosoda (IROS 1996) gives the robot seven action primitives
(Fig. 3a): forward, forward-left, forward-right, backward, backward-left, backward-right, stop.
Each is one motor command held for one control step: a target speed and a steering angle. The
vehicle does not reach its target at once: speed follows it under an acceleration limit, and at
speed the path curvature is capped by a lateral-acceleration (grip) limit, so a fast robot turns
wider than a slow one ("the speed is too high to turn", the paper's Fig. 10, moment 2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum
from functools import cached_property

__all__ = ["Primitive", "CarModel"]


class Primitive(IntEnum):
    """The seven action primitives, in the order of the Discrete(7) action space."""

    FORWARD = 0
    FORWARD_LEFT = 1
    FORWARD_RIGHT = 2
    BACKWARD = 3
    BACKWARD_LEFT = 4
    BACKWARD_RIGHT = 5
    STOP = 6


# (speed sign, steering sign) of each primitive; left steering is positive (counter-clockwise).
_COMMANDS: dict[Primitive, tuple[int, int]] = {
    Primitive.FORWARD: (1, 0),
    Primitive.FORWARD_LEFT: (1, 1),
    Primitive.FORWARD_RIGHT: (1, -1),
    Primitive.BACKWARD: (-1, 0),
    Primitive.BACKWARD_LEFT: (-1, 1),
    Primitive.BACKWARD_RIGHT: (-1, -1),
    Primitive.STOP: (0, 0),
}


@dataclass(frozen=True)
class CarModel:
    """Bicycle-model kinematics with speed and grip limits.

    Attributes:
        forward_speed_mps: target speed of the forward primitives.
        backward_speed_mps: target speed (magnitude) of the backward primitives.
        steering_deg: steering angle of the turning primitives.
        wheelbase_m: distance between the axles; curvature = tan(steering) / wheelbase.
        acceleration_mps2: largest change of speed per second.
        lateral_acceleration_mps2: grip limit; |curvature| <= this / speed^2.
    """

    forward_speed_mps: float = 0.6
    backward_speed_mps: float = 0.3
    steering_deg: float = 40.0
    wheelbase_m: float = 0.16
    acceleration_mps2: float = 2.0
    lateral_acceleration_mps2: float = 1.2

    @cached_property
    def _command_table(self) -> tuple[tuple[float, float], ...]:
        curvature = math.tan(math.radians(self.steering_deg)) / self.wheelbase_m
        table = []
        for primitive in Primitive:
            speed_sign, steer_sign = _COMMANDS[primitive]
            speed = self.forward_speed_mps if speed_sign > 0 else self.backward_speed_mps
            table.append((speed_sign * speed, steer_sign * curvature))
        return tuple(table)

    def command(self, primitive: int) -> tuple[float, float]:
        """Target speed (m/s, negative backwards) and steering curvature (1/m) of a primitive."""
        return self._command_table[primitive]

    def next_speed(self, speed: float, target_speed: float, dt: float) -> float:
        """Speed after dt seconds of accelerating toward the target under the acceleration limit."""
        step = self.acceleration_mps2 * dt
        return speed + max(-step, min(step, target_speed - speed))

    def path_curvature(self, speed: float, steering_curvature: float) -> float:
        """Curvature actually driven: the steering's, capped by the grip limit at this speed."""
        speed_sq = speed * speed
        if speed_sq * abs(steering_curvature) <= self.lateral_acceleration_mps2:
            return steering_curvature
        return math.copysign(self.lateral_acceleration_mps2 / speed_sq, steering_curvature)

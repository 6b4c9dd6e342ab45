"""A hand-written reactive shooter: what a person would program from the paper's five features.

The reactive counterpart of the scripted shooter (`issrl.envs.scripted`): the same job, with only
what the learner sees, the observation (ball x and size, goal x, size and orientation, a lost
object at +-2 by the side it left). It keeps no memory between steps and holds no reference to
the environment, so it is a function of the current observation alone: a reactive policy, the
kind the paper's states can express. Its success per start preset (`issrl calibrate`) is a lower
bound on what any policy over those states can reach, the "reactive ceiling" the learner is held
against.

The rule (image positions are right-positive, in half image widths):

1. Ball lost: turn forward toward the side it was lost on.
2. Alignment error e = goal x - ball x (the goal's side of the ball in the image; with the goal
   lost, +-1 by its lost side). When the robot is on the ball-goal line behind the ball, e = 0.
3. Close to the ball (ball size > `near_size`) and badly misaligned (|e| > `back_off_error`):
   back away, steering so that the nose turns toward the goal's side.
4. Otherwise steer to hold the ball at image x = clip(k e, +-`max_offset`): with the goal to the
   right of the ball the robot passes the ball on its left and comes round behind it. The gain k
   grows with distance (a far ball shows the off-line angle shrunk by parallax): `gain_far` for a
   tiny ball, falling linearly to `gain_near` at ball size `push_size`; from there on the robot
   is pushing, and `gain_push` keeps the ball nearly centred. Within `dead_band` of the wanted
   position it drives straight on.

The defaults were chosen by a small grid over these settings on trial seeds 1000-1149 of the
`paper` and `easy` starts, which the calibration (seeds 0-499) does not use.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from issrl.envs.car import Primitive

__all__ = ["FeatureController"]


@dataclass(frozen=True)
class FeatureController:
    """Reactive shooter over the five features: `controller(observation) -> primitive`.

    Args:
        gain_far: offset gain k for a ball of size 0 (far away).
        gain_near: k at ball size `push_size`.
        gain_push: k while pushing (ball size >= `push_size`).
        push_size: ball size from which the robot counts as pushing.
        max_offset: largest wanted ball image position |k e|.
        dead_band: image distance from the wanted position within which it drives straight.
        near_size: ball size above which a misaligned robot backs away.
        back_off_error: |e| above which a robot that close backs away.
    """

    gain_far: float = 6.0
    gain_near: float = 3.0
    gain_push: float = 0.5
    push_size: float = 0.31
    max_offset: float = 0.7
    dead_band: float = 0.14
    near_size: float = 0.3
    back_off_error: float = 0.4

    def __call__(self, observation: np.ndarray) -> int:
        ball_x, ball_size, goal_x, goal_size, _ = (float(v) for v in observation)
        if ball_size == 0.0:
            return int(Primitive.FORWARD_RIGHT if ball_x > 0.0 else Primitive.FORWARD_LEFT)
        error = (1.0 if goal_x > 0.0 else -1.0) if goal_size == 0.0 else goal_x - ball_x
        if ball_size > self.near_size and abs(error) > self.back_off_error:
            # Reversing with the wheels to the left turns the nose to the right, toward the goal.
            return int(Primitive.BACKWARD_LEFT if error > 0.0 else Primitive.BACKWARD_RIGHT)
        if ball_size >= self.push_size:
            gain = self.gain_push
        else:
            gain = self.gain_far + (self.gain_near - self.gain_far) * ball_size / self.push_size
        wanted = max(-self.max_offset, min(self.max_offset, gain * error))
        if ball_x - wanted > self.dead_band:
            return int(Primitive.FORWARD_RIGHT)
        if ball_x - wanted < -self.dead_band:
            return int(Primitive.FORWARD_LEFT)
        return int(Primitive.FORWARD)

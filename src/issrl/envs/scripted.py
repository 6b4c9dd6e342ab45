"""A scripted shooter that sees the ground truth: proof that the task is solvable, and its ceiling.

It is no learner and not the paper's method: it reads the robot's and the ball's true positions
from the simulator (knowledge the learner never gets) and drives to a staging pose behind the ball
on the ball-goal line, then pushes. The staging pose is reached along the shortest Dubins path
(forward driving at the car's turning radius) that keeps clear of the ball and inside the walls,
re-planned at every step, so contacts and the ball's motion are corrected as they happen.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym

from issrl.envs.car import Primitive
from issrl.envs.dubins import dubins_paths
from issrl.envs.soccer import SoccerShootEnv

__all__ = ["ScriptedShooter"]

_EXTRA_STAGE_M = (0.0, 0.3, 0.6, 1.0)
"""Extra distances behind the nearest staging pose that the approach may aim for instead."""

_SEGMENT_PRIMITIVE = {"L": Primitive.FORWARD_LEFT, "S": Primitive.FORWARD, "R": Primitive.FORWARD_RIGHT}


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


class ScriptedShooter:
    """Ground-truth controller for `SoccerShootEnv`: reach a pose behind the ball, then push.

    Args:
        env: the environment (wrapped or not); its simulator state is read at every call.
        stage_distance_m: gap between the robot's bumper and the ball at the staging pose.
        push_tolerance_m: largest sideways offset from the ball-goal line to keep pushing.
        push_heading_deg: largest heading error from the ball-goal direction to keep pushing.
        clearance_m: how far the planned path keeps the robot's body from the ball.
        reverse_steps: length of the reverse manoeuvre used when no clear path exists.
    """

    def __init__(
        self,
        env: gym.Env,
        stage_distance_m: float = 0.3,
        push_tolerance_m: float = 0.06,
        push_heading_deg: float = 20.0,
        clearance_m: float = 0.06,
        reverse_steps: int = 12,
    ) -> None:
        unwrapped = env.unwrapped
        if not isinstance(unwrapped, SoccerShootEnv):
            raise TypeError(f"ScriptedShooter drives SoccerShootEnv, not {type(unwrapped).__name__}")
        self.env = unwrapped
        self.stage_distance_m = stage_distance_m
        self.push_tolerance_m = push_tolerance_m
        self.push_heading_deg = push_heading_deg
        self.clearance_m = clearance_m
        self.reverse_steps = reverse_steps
        self._reverse_left = 0


    def __call__(self, observation: Any = None) -> int:
        """The primitive to execute now (the observation is ignored: the controller sees the truth)."""
        env = self.env
        if env.elapsed_steps == 0:
            self._reverse_left = 0
        if self._reverse_left > 0:
            self._reverse_left -= 1
            return int(Primitive.BACKWARD)
        x, y, heading = env.robot_pose
        bx, by = env.ball_position
        # Aim inside the mouth, toward the side the ball is on, so the line never grazes a post.
        aim_x = env.field_length_m + env.goal_depth_m / 2.0
        aim_y = max(-env.mouth_width_m / 6.0, min(env.mouth_width_m / 6.0, 0.25 * by))
        line = math.atan2(aim_y - by, aim_x - bx)
        ux, uy = math.cos(line), math.sin(line)
        contact = env.ball_radius + env.robot_length_m / 2.0
        along = (x - bx) * ux + (y - by) * uy
        across = -(x - bx) * uy + (y - by) * ux
        pushing_range = -contact - self.stage_distance_m - 0.1 < along < -contact + 0.05
        if (
            pushing_range
            and abs(across) < self.push_tolerance_m
            and abs(_wrap(heading - line)) < math.radians(self.push_heading_deg)
        ):
            return self._push(x, y, heading, bx + 0.3 * ux, by + 0.3 * uy)
        return self._approach((x, y, heading), (bx, by, line), contact)

    def _push(self, x: float, y: float, heading: float, tx: float, ty: float) -> int:
        """Drive forward at a point just past the ball along the ball-goal line."""
        bearing = _wrap(math.atan2(ty - y, tx - x) - heading)
        if bearing > math.radians(4.0):
            return int(Primitive.FORWARD_LEFT)
        if bearing < -math.radians(4.0):
            return int(Primitive.FORWARD_RIGHT)
        return int(Primitive.FORWARD)

    def _approach(self, pose: tuple[float, float, float], ball: tuple[float, float, float], contact: float) -> int:
        """First segment of the shortest clear Dubins path to a staging pose; back up if none is clear."""
        _, kind = self._path_cost(pose, ball, contact)
        if kind is None:
            self._reverse_left = self.reverse_steps - 1
            return int(Primitive.BACKWARD)
        return int(_SEGMENT_PRIMITIVE[kind])

    def _inside(self, x: float, y: float, margin: float) -> bool:
        """Whether a robot centre at (x, y) keeps `margin` metres from the walls."""
        env = self.env
        x_max = env.field_length_m + env.behind_goal_m
        return margin < x < x_max - margin and abs(y) < env.field_width_m / 2.0 - margin

    def _path_cost(
        self, pose: tuple[float, float, float], ball: tuple[float, float, float], contact: float
    ) -> tuple[float, str | None]:
        """Length of the shortest clear Dubins path to a staging pose, and its first segment's kind.

        Staging poses lie on the ball-goal line behind the ball at several distances; a farther
        one costs its extra distance, so a car too close to turn onto the near pose runs out to a
        farther one along a straight line instead of looping. (inf, None) if no path is clear.
        """
        env = self.env
        bx, by, line = ball
        ux, uy = math.cos(line), math.sin(line)
        _, steering = env.car.command(Primitive.FORWARD_LEFT)
        radius = 1.05 / abs(env.car.path_curvature(env.car.forward_speed_mps, steering))
        keep_out = contact + self.clearance_m
        best, best_cost = None, math.inf
        for extra in _EXTRA_STAGE_M:
            back = contact + self.stage_distance_m + extra
            stage = (bx - back * ux, by - back * uy, line)
            for path in dubins_paths(pose, stage, radius):
                if path.length + extra >= best_cost:
                    break
                poses = path.sample(*pose, radius, spacing=0.05)
                if all(math.hypot(px - bx, py - by) > keep_out and self._inside(px, py, 0.15) for px, py, _ in poses):
                    best, best_cost = path, path.length + extra
                    break
        if best is None:
            return math.inf, None
        # A segment shorter than one step's travel is over before the next decision: skip it, or
        # the car overshoots the tangent point and the next plan is a loop.
        travel = env.car.forward_speed_mps * env.control_dt_s
        first = next((k for k, seg in zip(best.kinds, best.lengths) if seg > travel), best.kinds[-1])
        return best_cost, first

"""Start distributions of the soccer task: where robot and ball are placed at the start of a trial.

The paper gives no start distribution, yet it decides how hard the task is far more than any
learner setting (docs/design.md). Two presets are fixed geometries (`easy`: behind the ball on
the ball-goal line; `anywhere`: uniform). The presets in between are `ManoeuvreStart` ranges: the
ball and the goal both in view, the robot off the ball-goal line by an angle drawn from a range,
so that it must manoeuvre before it can push (the paper's Fig. 10). `paper` and `wide` are two such
ranges; `issrl calibrate --off-line LOW HIGH` measures others.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

__all__ = ["ManoeuvreStart", "MANOEUVRE_STARTS", "START_PRESETS", "check_start", "sample_start"]

Pose = tuple[float, float, float]
Point = tuple[float, float]

_MAX_PLACEMENT_TRIES = 10_000


@dataclass(frozen=True)
class ManoeuvreStart:
    """Ball and goal in view, robot off the ball-goal line (the `paper` and `wide` presets).

    A start is drawn as: the ball `ball_from_goal_m` before the goal line, at least 0.4 m from the
    side walls; the robot `robot_distance_m` from the ball, in the direction that makes an angle
    drawn from `off_line_deg` (either side, with equal chance) with the ball-goal line behind the
    ball; its heading the direction to the ball plus a uniform error within +-`heading_deg`.
    Draws that leave the robot outside the walls, or (with `in_view`) ball or goal out of view,
    are redrawn.

    Args:
        off_line_deg: (low, high) angle between the robot->ball and the ball->goal directions.
        robot_distance_m: (low, high) distance of the robot's centre from the ball's.
        heading_deg: largest heading error from the direction to the ball.
        ball_from_goal_m: (low, high) distance of the ball before the goal line.
        in_view: whether ball and goal must both be in view at the start.
    """

    off_line_deg: tuple[float, float]
    robot_distance_m: tuple[float, float]
    heading_deg: float
    ball_from_goal_m: tuple[float, float] = (0.4, 1.6)
    in_view: bool = True

    def __post_init__(self) -> None:
        for name in ("off_line_deg", "robot_distance_m", "ball_from_goal_m"):
            low, high = getattr(self, name)
            if not (math.isfinite(low) and math.isfinite(high) and 0.0 <= low <= high):
                raise ValueError(f"{name}={getattr(self, name)!r} must be finite with 0 <= low <= high")
        if self.off_line_deg[1] > 180.0:
            raise ValueError(f"off_line_deg={self.off_line_deg!r} must lie within 0-180 degrees")
        if not (math.isfinite(self.heading_deg) and 0.0 <= self.heading_deg <= 180.0):
            raise ValueError(f"heading_deg={self.heading_deg!r} must lie in [0, 180]")

    def __str__(self) -> str:
        low, high = self.off_line_deg
        near, far = self.robot_distance_m
        view = "" if self.in_view else ", objects may be out of view"
        return f"{low:g}-{high:g} deg off the line, {near:g}-{far:g} m, heading +-{self.heading_deg:g} deg{view}"

    def sample(
        self, rng: np.random.Generator, length_m: float, half_width_m: float
    ) -> tuple[tuple[float, float, float], tuple[float, float]]:
        """One robot pose (x, y, heading) and ball position, before the validity check.

        The draws come in one fixed order (ball x, ball y, angle, side, distance, heading), so a
        range that equals an earlier one replays its starts exactly.
        """
        ball = (length_m - rng.uniform(*self.ball_from_goal_m), rng.uniform(-half_width_m + 0.4, half_width_m - 0.4))
        to_goal = math.atan2(-ball[1], length_m - ball[0])
        off_line = math.radians(rng.uniform(*self.off_line_deg)) * rng.choice((-1.0, 1.0))
        distance = rng.uniform(*self.robot_distance_m)
        rx = ball[0] - distance * math.cos(to_goal + off_line)
        ry = ball[1] - distance * math.sin(to_goal + off_line)
        to_ball = math.atan2(ball[1] - ry, ball[0] - rx)
        return (rx, ry, to_ball + math.radians(rng.uniform(-self.heading_deg, self.heading_deg))), ball


MANOEUVRE_STARTS: dict[str, ManoeuvreStart] = {
    "paper": ManoeuvreStart(off_line_deg=(20.0, 90.0), robot_distance_m=(0.35, 1.0), heading_deg=30.0),
    "wide": ManoeuvreStart(off_line_deg=(20.0, 150.0), robot_distance_m=(0.35, 1.5), heading_deg=180.0, in_view=False),
}
"""The manoeuvre presets. `paper`: the robot 20-90 degrees off the ball-goal line, 0.35-1.0 m from
the ball, facing it within 30 degrees; measured within the features' reach (docs/environment.md,
"Choosing the `paper` starts"). `wide`: farther
off the line (up to 150 degrees, beside and ahead of the ball), up to 1.5 m away and facing
anywhere, so ball and goal are often out of view at the start: the stress test for what a
reactive policy cannot remember."""

START_PRESETS = ("easy", "paper", "wide", "anywhere")
"""Named start distributions (see `SoccerShootEnv`, Starting State)."""


def check_start(start: object) -> str | ManoeuvreStart:
    """A preset name or a `ManoeuvreStart`, else a ValueError naming the value."""
    if isinstance(start, ManoeuvreStart) or start in START_PRESETS:
        return start  # type: ignore[return-value]
    raise ValueError(f"unknown start preset {start!r}; known: {list(START_PRESETS)} or a ManoeuvreStart")


def sample_start(
    start: str | ManoeuvreStart,
    rng: np.random.Generator,
    *,
    length_m: float,
    half_width_m: float,
    ball_radius_m: float,
    robot_radius_m: float,
    in_view: Callable[[Pose, Point], bool],
) -> tuple[Pose, Point]:
    """A robot pose (x, y, heading) and ball position from a start preset, redrawn until valid.

    Valid: the robot inside the walls and clear of the ball, and for a `ManoeuvreStart` with
    `in_view`, ball and goal both seen (`in_view(robot, ball)`). `easy`: ball 0.8-2.0 m before the
    goal, robot 0.25-0.55 m behind it on the goal-ball line facing the ball within 10 degrees;
    `anywhere`: ball and robot pose uniform.
    """
    start = MANOEUVRE_STARTS.get(start, start) if isinstance(start, str) else start
    length = length_m
    margin = ball_radius_m + 0.05
    robot_clear = ball_radius_m + robot_radius_m + 0.05
    robot_margin = robot_radius_m + 0.02
    for _ in range(_MAX_PLACEMENT_TRIES):
        if start == "easy":
            ball = (length - rng.uniform(0.8, 2.0), rng.uniform(-0.4, 0.4))
            aim = math.atan2(0.0 - ball[1], length - ball[0])
            back = robot_clear + rng.uniform(0.0, 0.3)
            robot = (ball[0] - back * math.cos(aim), ball[1] - back * math.sin(aim), aim + math.radians(rng.uniform(-10.0, 10.0)))
        elif isinstance(start, ManoeuvreStart):
            robot, ball = start.sample(rng, length, half_width_m)
        else:
            ball = (rng.uniform(margin, length - margin), rng.uniform(-half_width_m + margin, half_width_m - margin))
            robot = (
                rng.uniform(0.3, length - 0.3),
                rng.uniform(-half_width_m + 0.3, half_width_m - 0.3),
                rng.uniform(-math.pi, math.pi),
            )
        inside = robot_margin < robot[0] < length - robot_margin and abs(robot[1]) < half_width_m - robot_margin
        if not inside or math.hypot(robot[0] - ball[0], robot[1] - ball[1]) < robot_clear:
            continue
        if not isinstance(start, ManoeuvreStart) or not start.in_view or in_view(robot, ball):
            return robot, ball
    raise RuntimeError(f"no valid start found for preset {start!r} in {_MAX_PLACEMENT_TRIES} tries")

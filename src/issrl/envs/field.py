"""The soccer task's physical world in pymunk: field walls, goal, ball and robot (sections 5-6).

Seen from above: the floor's drag on the ball acts through the space's `damping`; the robot is a
box driven through a kinematic control body, a pivot joint and a gear joint of bounded force, so
that every contact (robot-ball, ball-walls, ball-posts, robot-walls) is the engine's.
"""

from __future__ import annotations

from typing import Protocol

import pymunk

__all__ = ["FieldParameters", "build_world"]


class FieldParameters(Protocol):
    """The geometry and masses `build_world` reads (`SoccerShootEnv`'s attributes)."""

    field_length_m: float
    field_width_m: float
    behind_goal_m: float
    mouth_width_m: float
    goal_depth_m: float
    post_radius_m: float
    wall_radius_m: float
    ball_mass_kg: float
    ball_restitution: float
    ball_damping_per_s: float
    robot_length_m: float
    robot_width_m: float
    robot_mass_kg: float
    drive_max_force_n: float
    drive_max_torque_nm: float


def build_world(
    env: FieldParameters, ball_radius: float
) -> tuple[pymunk.Space, pymunk.Body, pymunk.Body, pymunk.Body]:
    """A fresh space with the walls and the goal, and the ball, robot and robot's control body
    (all at the origin until placed): (space, ball, robot, control)."""
    space = pymunk.Space()
    space.gravity = (0.0, 0.0)
    # Seen from above, the floor's drag acts through `damping`: the fraction of velocity a free
    # body keeps after one second. The robot is held by its drive joints, so only the ball feels it.
    space.damping = env.ball_damping_per_s
    length, half_w = env.field_length_m, env.field_width_m / 2.0
    back = length + env.behind_goal_m
    mouth, depth = env.mouth_width_m / 2.0, env.goal_depth_m
    segments = [
        ((0.0, -half_w), (back, -half_w)),  # right side wall
        ((0.0, half_w), (back, half_w)),  # left side wall
        ((0.0, -half_w), (0.0, half_w)),  # own end wall
        ((back, -half_w), (back, half_w)),  # wall behind the goal-line strip
        ((length, mouth), (length + depth, mouth)),  # net, left side
        ((length, -mouth), (length + depth, -mouth)),  # net, right side
        ((length + depth, -mouth), (length + depth, mouth)),  # net, back
    ]
    statics: list[pymunk.Shape] = []
    for a, b in segments:
        wall = pymunk.Segment(space.static_body, a, b, env.wall_radius_m)
        wall.elasticity, wall.friction = 0.5, 0.5
        statics.append(wall)
    for y in (mouth, -mouth):
        post = pymunk.Circle(space.static_body, env.post_radius_m, (length, y))
        post.elasticity, post.friction = 0.6, 0.5
        statics.append(post)
    space.add(*statics)

    ball_moment = pymunk.moment_for_circle(env.ball_mass_kg, 0.0, ball_radius)
    ball_body = pymunk.Body(env.ball_mass_kg, ball_moment)
    ball_shape = pymunk.Circle(ball_body, ball_radius)
    ball_shape.elasticity, ball_shape.friction = env.ball_restitution, 0.3
    space.add(ball_body, ball_shape)

    size = (env.robot_length_m, env.robot_width_m)
    robot_body = pymunk.Body(env.robot_mass_kg, pymunk.moment_for_box(env.robot_mass_kg, size))
    robot_shape = pymunk.Poly.create_box(robot_body, size, radius=0.005)
    robot_shape.elasticity, robot_shape.friction = 0.7, 0.6
    control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    pivot = pymunk.PivotJoint(control, robot_body, (0.0, 0.0), (0.0, 0.0))
    pivot.max_bias, pivot.max_force = 0.0, env.drive_max_force_n
    gear = pymunk.GearJoint(control, robot_body, 0.0, 1.0)
    gear.max_bias, gear.max_force = 0.0, env.drive_max_torque_nm
    space.add(robot_body, robot_shape, control, pivot, gear)

    return space, ball_body, robot_body, control

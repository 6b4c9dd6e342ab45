"""The soccer shooting task of Takahashi, Asada and Hosoda (IROS 1996), sections 5-7, on pymunk.

A car-like robot with one forward camera must push or kick a ball into a goal. The learner sees
only the paper's five image features of the ball and the goal; the geometry, the camera and the
vehicle are unknown to it. Physics (contacts of robot, ball, walls and goal posts, the ball's
rolling) is simulated by the pymunk 2D rigid-body engine, seen from above.

This file is over 400 lines on purpose: an environment reads top to bottom in one file (Gymnasium's
classic_control, STYLE.md), and its class docstring's fixed sections alone take 110. What is not the
trial's own loop lives beside it: the world's bodies (`field.py`), the start distributions
(`starts.py`), the five features from the camera's views (`features.py`), argument checks
(`validation.py`) and pictures (`rendering.py`).
"""

from __future__ import annotations

import math
import operator
from collections.abc import Sequence
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
import pymunk
from gymnasium import spaces

from issrl.envs.camera import Camera, ObjectView
from issrl.envs.camera_image import CameraRenderer, FieldGeometry
from issrl.envs.car import CarModel, Primitive
from issrl.envs.detection import ColourDetector
from issrl.envs.features import LOST_POSITION, FeatureReader
from issrl.envs.field import build_world
from issrl.envs.starts import START_PRESETS, ManoeuvreStart, check_start, sample_start
from issrl.envs.validation import check_fraction, check_nonnegative, check_positive

__all__ = ["SoccerShootEnv", "START_PRESETS", "LOST_POSITION", "OBSERVATION_MODES", "RENDER_VIEWS"]

OBSERVATION_MODES = ("geometric", "image", "pixels")
"""Where the observation comes from (see the class docstring, Observation Space)."""

RENDER_VIEWS = ("scene", "camera")
"""What `render()` draws: the top-down scene, or the camera image beside its detected image."""

_GRAVITY_MPS2 = 9.81


class SoccerShootEnv(gym.Env[np.ndarray, np.int64]):
    """Shoot a ball into a goal with a car-like robot that sees five image features.

    ## Description
    A walled field of `field_length_m` x `field_width_m` metres, x along its length, y across it,
    origin at the middle of the back wall. The goal is at the far end, x = `field_length_m`: two
    posts `mouth_width_m` apart, a net box `goal_depth_m` deep behind the goal line, and a strip of
    floor behind the goal line on both sides of the goal, walled at its back. The ball is a sphere of
    `ball_radius_m` rolling on the floor (speed loss by `ball_damping_per_s` and rolling resistance
    `ball_rolling_friction`). The robot is a radio-controlled car (a box `robot_length_m` x
    `robot_width_m`) driven through pymunk constraints, so it pushes the ball and is stopped by walls
    and posts by the engine's contacts. The camera looks forward from the robot (65 degree horizontal
    field of view, tilted down, `camera`).

    ## Observation Space
    With `observation_mode="geometric"` (default) or `"image"`, `Box(5,)` float32, the paper's
    features (section 5): computed from the scene's geometry (`Camera.view_ball` / `view_goal`), or
    by colour detection and pixel moments in the rendered camera image (`camera_image()`,
    `issrl.envs.detection`) as the paper's robot did. With `"pixels"`, the camera image itself,
    `Box(0, 255, (height_px, width_px, 3), uint8)`, for pixel-based learners.

    | index | feature            | min   | max  | unit                                          |
    |-------|--------------------|-------|------|-----------------------------------------------|
    | 0     | ball x-position    | -L    | L    | image x / half image width (right positive)   |
    | 1     | ball size          | 0     | 1    | sqrt(image area / image area of the frame)    |
    | 2     | goal x-position    | -L    | L    | image x / half image width (right positive)   |
    | 3     | goal size          | 0     | 1    | sqrt(image area / image area of the frame)    |
    | 4     | goal orientation   | -pi/2 | pi/2 | rad, the goal image's principal axis nearest  |
    |       |                    |       |      | horizontal, within (-pi/4, pi/4]              |

    Features are the moments of the part of an object inside the image. L = `LOST_POSITION` = 2.
    A lost object (fewer than `Camera.min_area_px` of it in the image: outside the field of view,
    or the ball below the image's lower edge, hidden by the robot's own body; in image mode also
    hidden behind the body or undetected) has position +L if it was last seen on the right
    half of the image, -L if on the left (before it was ever seen: the side it lies on), and size
    and orientation 0. Goal orientation is 0 head-on, positive when the goal is seen from its left
    (robot at y > 0), negative from its right.

    ## Action Space
    `Discrete(7)`, the paper's primitives (`issrl.envs.car.Primitive`): 0 forward, 1 forward-left,
    2 forward-right, 3 backward, 4 backward-left, 5 backward-right, 6 stop. Each is held for one
    control step of `control_dt_s` (1/30 s, the paper's 30 ms sampling).

    ## Dynamics
    Bicycle kinematics (`CarModel`): speed approaches the primitive's target under an acceleration
    limit, curvature is the steering's capped by a grip limit. The commanded motion drives a
    kinematic control body joined to the robot by a pivot and a gear joint of bounded force, so
    contacts act on the robot like on any rigid body. `physics_substeps` engine steps per control step.

    ## Reward
    +1 when the whole ball has crossed the goal line between the posts; `step_penalty` (default 0)
    subtracted on every other step.

    ## Starting State
    Robot and ball placed at random (`start`, or `reset(options={"start": ...})`), by a preset
    name or a `ManoeuvreStart` range (`issrl.envs.starts`):
    - `easy`: ball 0.8-2.0 m before the goal, robot 0.25-0.55 m behind it on the goal-ball line,
      facing the ball within 10 degrees (the predecessor's "learning from easy missions").
    - `paper` (default): ball 0.4-1.6 m before the goal; robot 0.35-1.0 m from the ball, facing it
      within 30 degrees, with ball and goal both in view, and not lined up: the robot->ball and
      ball->goal directions differ by 20 to 90 degrees, so it must manoeuvre (the paper's Fig. 10).
      Chosen by measurement (`issrl calibrate`): one primitive alone and random primitives score
      a few per cent, while a controller that sees only the five features scores most shots, so
      what the robot must do is visible to it (docs/environment.md, "Choosing the `paper` starts",
      gives the trade-off against other ranges).
    - `wide`: as `paper`, but 20-150 degrees off the line, 0.35-1.5 m from the ball and facing
      anywhere: ball and goal are often out of view at the start: the stress test for what a
      policy without memory cannot know.
    - `anywhere`: ball and robot pose uniform over the field; objects often out of view.

    ## Episode End
    Terminated: a goal (reward +1, `info["end_reason"] == "goal"`), or the ball's centre over the
    goal line outside the mouth (ball out of play, a failure: `"out_of_play"`). Truncated: the time
    limit, applied by the registry's `max_episode_steps` (450 steps, 15 s) through Gymnasium's
    `TimeLimit` wrapper; `info["end_reason"]` stays None there and a learner should bootstrap.

    ## Arguments
    `start`, `ball_radius_m` (also per trial, `reset(options={"ball_radius": r})`, for the paper's
    Fig. 6), `ball_mass_kg`, `ball_restitution`, `ball_damping_per_s`, `ball_rolling_friction`,
    `mouth_width_m`, `step_penalty`, `car` (a `CarModel`), `camera` (a `Camera`), and the noise of
    the "real robot" condition (section 7), all off by default: `sensor_noise_std` (per feature,
    added to visible features), `missed_detection_prob` (per object per step), `motor_noise_std`
    (relative noise on speed and steering), `actuation_delay` (each command acts one step late),
    `stray_pixels` (per step, that many random pixels of the camera image get random colours:
    image noise for the "image" and "pixels" modes). `observation_mode`, `detector` (a
    `ColourDetector`). `render_mode`: "rgb_array" or "human" (a pygame window; `pip install
    issrl[window]`); `render_view`: "scene" (top-down picture with the camera image inset) or
    "camera" (the camera image beside its detected image, the paper's Fig. 8).

    ## Version History
    - v0: first version.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 30}

    # Field and goal geometry, metres.
    field_length_m = 3.5
    field_width_m = 2.6
    goal_depth_m = 0.4
    goal_height_m = 0.40
    wall_height_m = 0.15
    behind_goal_m = 0.5
    post_radius_m = 0.03
    wall_radius_m = 0.02
    # Robot body.
    robot_length_m = 0.30
    robot_width_m = 0.20
    robot_height_m = 0.12
    robot_mass_kg = 2.0
    # Drive constraints: the largest force/torque the motors can exert against contacts.
    drive_max_force_n = 60.0
    drive_max_torque_nm = 20.0

    def __init__(
        self,
        render_mode: str | None = None,
        start: str | ManoeuvreStart = "paper",
        ball_radius_m: float = 0.08,
        ball_mass_kg: float = 0.3,
        ball_restitution: float = 0.6,
        ball_damping_per_s: float = 0.85,
        ball_rolling_friction: float = 0.02,
        mouth_width_m: float = 0.9,
        step_penalty: float = 0.0,
        control_dt_s: float = 1.0 / 30.0,
        physics_substeps: int = 2,
        car: CarModel | None = None,
        camera: Camera | None = None,
        sensor_noise_std: float | Sequence[float] = 0.0,
        missed_detection_prob: float = 0.0,
        motor_noise_std: float = 0.0,
        actuation_delay: bool = False,
        stray_pixels: int = 0,
        observation_mode: str = "geometric",
        detector: ColourDetector | None = None,
        render_view: str = "scene",
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode={render_mode!r} is not one of {self.metadata['render_modes']}")
        if observation_mode not in OBSERVATION_MODES:
            raise ValueError(f"observation_mode={observation_mode!r} is not one of {list(OBSERVATION_MODES)}")
        if render_view not in RENDER_VIEWS:
            raise ValueError(f"render_view={render_view!r} is not one of {list(RENDER_VIEWS)}")
        if not isinstance(stray_pixels, int) or isinstance(stray_pixels, bool) or stray_pixels < 0:
            raise ValueError(f"stray_pixels={stray_pixels!r} must be a non-negative integer")
        self.render_mode = render_mode
        self.render_view = render_view
        self.observation_mode = observation_mode
        self.stray_pixels = stray_pixels
        self.detector = detector if detector is not None else ColourDetector()
        self.start = check_start(start)
        self.ball_radius_m = check_positive("ball_radius_m", ball_radius_m)
        self.ball_mass_kg = check_positive("ball_mass_kg", ball_mass_kg)
        self.ball_restitution = check_fraction("ball_restitution", ball_restitution)
        self.ball_damping_per_s = check_fraction("ball_damping_per_s", ball_damping_per_s)
        self.ball_rolling_friction = check_nonnegative("ball_rolling_friction", ball_rolling_friction)
        self.mouth_width_m = check_positive("mouth_width_m", mouth_width_m)
        if self.mouth_width_m >= self.field_width_m:
            raise ValueError(f"mouth_width_m={mouth_width_m!r} must be narrower than the field ({self.field_width_m} m)")
        self.step_penalty = check_nonnegative("step_penalty", step_penalty)
        self.control_dt_s = check_positive("control_dt_s", control_dt_s)
        if not isinstance(physics_substeps, int) or physics_substeps < 1:
            raise ValueError(f"physics_substeps={physics_substeps!r} must be a positive integer")
        self.physics_substeps = physics_substeps
        self.car = car if car is not None else CarModel()
        self.camera = camera if camera is not None else Camera()
        self.motor_noise_std = check_nonnegative("motor_noise_std", motor_noise_std)
        self.actuation_delay = bool(actuation_delay)

        self.action_space = spaces.Discrete(len(Primitive))
        low = np.array([-LOST_POSITION, 0.0, -LOST_POSITION, 0.0, -math.pi / 2], dtype=np.float32)
        high = np.array([LOST_POSITION, 1.0, LOST_POSITION, 1.0, math.pi / 2], dtype=np.float32)
        self.features = FeatureReader(
            sensor_noise_std, check_fraction("missed_detection_prob", missed_detection_prob),
            low.astype(np.float64), high.astype(np.float64),
        )
        if observation_mode == "pixels":
            shape = (self.camera.height_px, self.camera.width_px, 3)
            self.observation_space = spaces.Box(low=0, high=255, shape=shape, dtype=np.uint8)
        else:
            self.observation_space = spaces.Box(low=low, high=high, dtype=np.float32)
        self.renderer = CameraRenderer(
            self.camera,
            FieldGeometry(
                x_min=0.0,
                x_max=self.field_length_m + self.behind_goal_m,
                half_width=self.field_width_m / 2.0,
                wall_height_m=self.wall_height_m,
                goal_x=self.field_length_m,
                mouth_half_width=self.mouth_width_m / 2.0,
                goal_height_m=self.goal_height_m,
                robot_length_m=self.robot_length_m,
                robot_width_m=self.robot_width_m,
                robot_height_m=self.robot_height_m,
            ),
        )

        self._space: pymunk.Space | None = None
        self._observed_image: np.ndarray | None = None
        self._end_reason: str | None = None
        self._window: Any = None

    # ------------------------------------------------------------------ physics world
    def _build_world(self, ball_radius: float) -> None:
        """A fresh pymunk space: walls, goal, ball and robot (placed later by `set_state`)."""
        self._space, self._ball, self._robot, self._control = build_world(self, ball_radius)
        self._ball_radius = ball_radius

    # ------------------------------------------------------------------ starting state
    def _sample_start(self, start: str | ManoeuvreStart) -> tuple[tuple[float, float, float], tuple[float, float]]:
        """Robot pose (x, y, heading) and ball position drawn from a start preset (`starts.sample_start`)."""

        def in_view(robot: tuple[float, float, float], ball: tuple[float, float]) -> bool:
            ball_view = self.camera.view_ball(*robot, *ball, self._ball_radius)
            goal_view = self.camera.view_goal(*robot, self.field_length_m, self.mouth_width_m, self.goal_height_m)
            return ball_view.visible and goal_view.visible

        return sample_start(
            start, self.np_random, length_m=self.field_length_m, half_width_m=self.field_width_m / 2.0,
            ball_radius_m=self._ball_radius, robot_radius_m=math.hypot(self.robot_length_m, self.robot_width_m) / 2.0,
            in_view=in_view,
        )

    # ------------------------------------------------------------------ gymnasium API
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start a trial. Options: "start" (a preset name) and "ball_radius" (metres, kept afterwards)."""
        # The options are checked before anything changes, so a refused reset leaves the env as it was.
        options = dict(options or {})
        unknown = set(options) - {"start", "ball_radius"}
        if unknown:
            raise ValueError(f"unknown reset option(s) {sorted(unknown)}; known: ['ball_radius', 'start']")
        start = check_start(options.get("start", self.start))
        ball_radius_m = check_positive("ball_radius", options["ball_radius"]) if "ball_radius" in options else self.ball_radius_m
        super().reset(seed=seed)
        self.ball_radius_m = ball_radius_m
        self._build_world(self.ball_radius_m)
        robot_pose, ball_position = self._sample_start(start)
        self._pending_action = int(Primitive.STOP)
        self._elapsed_steps = 0
        self._start_name = start
        # Before anything has been seen, the memorised side is the side the object lies on.
        obs = self.set_state(robot_pose, ball_position)
        if self.render_mode == "human":
            self.render()
        return obs, self._get_info()

    def set_state(
        self,
        robot_pose: tuple[float, float, float],
        ball_position: tuple[float, float],
        ball_velocity: tuple[float, float] = (0.0, 0.0),
        robot_speed: float = 0.0,
    ) -> np.ndarray:
        """Place robot and ball by hand (after `reset`), for experiments, figures and tests.

        Args:
            robot_pose: (x, y, heading) in metres and radians.
            ball_position: (x, y) of the ball's centre, metres.
            ball_velocity: (vx, vy) of the ball, m/s.
            robot_speed: the car's current forward speed, m/s.

        Returns:
            The observation from the new state. The memorised lost-object sides are re-derived
            from where the objects now lie, as at `reset`.
        """
        if self._space is None:
            raise RuntimeError("set_state() called before reset()")
        values = [*robot_pose, *ball_position, *ball_velocity, robot_speed]
        if len(values) != 8 or not all(math.isfinite(float(v)) for v in values):
            raise ValueError(
                f"set_state needs finite numbers, got robot_pose={robot_pose!r}, ball_position={ball_position!r}, "
                f"ball_velocity={ball_velocity!r}, robot_speed={robot_speed!r}"
            )
        x, y, heading = (float(v) for v in robot_pose)
        for body in (self._robot, self._control):
            body.position, body.angle = (x, y), heading
            body.velocity, body.angular_velocity = (0.0, 0.0), 0.0
        self._ball.position = (float(ball_position[0]), float(ball_position[1]))
        self._ball.velocity = (float(ball_velocity[0]), float(ball_velocity[1]))
        self._speed = float(robot_speed)
        self._end_reason = None
        self.features.remember_sides(self._side_of(*self._ball.position), self._side_of(self.field_length_m, 0.0))
        self._space.reindex_shapes_for_body(self._robot)
        self._space.reindex_shapes_for_body(self._ball)
        self._read_bodies()
        return self._get_obs()

    def step(self, action: Any) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        if self._space is None:
            raise RuntimeError("step() called before reset()")
        if self._end_reason in ("goal", "out_of_play"):
            raise RuntimeError(f"step() called after the trial ended ({self._end_reason}); call reset()")
        action = self._check_action(action)
        if self.actuation_delay:
            action, self._pending_action = self._pending_action, action
        self._drive(action)

        self._elapsed_steps += 1
        self._read_bodies()
        bx, by = self._ball_xy
        r = self._ball_radius
        length = self.field_length_m
        terminated = False
        reward = -self.step_penalty
        if bx - r > length and abs(by) < self.mouth_width_m / 2.0:
            self._end_reason, terminated, reward = "goal", True, 1.0
        elif bx > length and abs(by) >= self.mouth_width_m / 2.0:
            self._end_reason, terminated = "out_of_play", True
        obs = self._get_obs()
        if self.render_mode == "human":
            self.render()
        return obs, reward, terminated, False, self._get_info()

    def _check_action(self, action: Any) -> int:
        """The action as an int, or a ValueError naming it (a faster `action_space.contains`)."""
        try:
            index = operator.index(action)
        except TypeError:
            index = -1
        if not 0 <= index < self.action_space.n or isinstance(action, bool):
            raise ValueError(f"action {action!r} is not in {self.action_space} (0..6, see issrl.envs.car.Primitive)")
        return index

    def _drive(self, action: int) -> None:
        """Hold one primitive for one control step: car kinematics drive the control body."""
        target_speed, steering = self.car.command(action)
        if self.motor_noise_std > 0.0:
            target_speed *= 1.0 + self.motor_noise_std * float(self.np_random.standard_normal())
            steering *= 1.0 + self.motor_noise_std * float(self.np_random.standard_normal())
        dt = self.control_dt_s
        self._speed = self.car.next_speed(self._speed, target_speed, dt)
        turn_rate = self._speed * self.car.path_curvature(self._speed, steering)
        sub_dt = dt / self.physics_substeps
        robot, control, space = self._robot, self._control, self._space
        assert space is not None
        control.angular_velocity = turn_rate
        for _ in range(self.physics_substeps):
            heading = robot.angle
            control.velocity = (self._speed * math.cos(heading), self._speed * math.sin(heading))
            space.step(sub_dt)
        # Rolling resistance: a constant deceleration mu_r g against the ball's motion.
        vx, vy = self._ball.velocity
        speed = math.hypot(vx, vy)
        if speed > 0.0:
            scale = max(0.0, speed - self.ball_rolling_friction * _GRAVITY_MPS2 * dt) / speed
            self._ball.velocity = (vx * scale, vy * scale)

    def _read_bodies(self) -> None:
        """Copy the bodies' state out of the engine once per step (pymunk reads are not free)."""
        x, y = self._robot.position
        self._robot_pose = (x, y, self._robot.angle)
        bx, by = self._ball.position
        self._ball_xy = (bx, by)
        bvx, bvy = self._ball.velocity
        self._ball_vxy = (bvx, bvy)

    # ------------------------------------------------------------------ sensor noise (read-only)
    @property
    def sensor_noise_std(self) -> tuple[float, ...]:
        """Per-feature noise on visible features (owned by `features`, the feature reader)."""
        return self.features.sensor_noise_std

    @property
    def missed_detection_prob(self) -> float:
        """Chance per object and step that a seen object is reported lost (owned by `features`)."""
        return self.features.missed_detection_prob

    # ------------------------------------------------------------------ ground truth (read-only)
    @property
    def robot_pose(self) -> tuple[float, float, float]:
        """The robot's (x, y, heading) now, metres and radians (what the learner never sees)."""
        return self._robot_pose

    @property
    def ball_position(self) -> tuple[float, float]:
        """The ball centre's (x, y) now, metres."""
        return self._ball_xy

    @property
    def ball_radius(self) -> float:
        """The ball's radius in this trial, metres (`ball_radius_m` from the trial's reset on)."""
        return self._ball_radius

    @property
    def elapsed_steps(self) -> int:
        """Control steps since the trial's reset."""
        return self._elapsed_steps

    # ------------------------------------------------------------------ sensing
    def _side_of(self, px: float, py: float) -> float:
        """+1 if a point lies to the robot's right, -1 to its left (the lost-object sign)."""
        x, y = self._robot.position
        heading = self._robot.angle
        left = -(px - x) * math.sin(heading) + (py - y) * math.cos(heading)
        return 1.0 if left < 0.0 else -1.0

    def views(self) -> tuple[ObjectView, ObjectView]:
        """Noise-free camera views of the ball and the goal from the current pose (ground truth)."""
        x, y, heading = self._robot_pose
        bx, by = self._ball_xy
        ball = self.camera.view_ball(x, y, heading, bx, by, self._ball_radius)
        goal = self.camera.view_goal(x, y, heading, self.field_length_m, self.mouth_width_m, self.goal_height_m)
        return ball, goal

    def camera_image(self, noise: bool = True) -> np.ndarray:
        """The camera's RGB image now, (height_px, width_px, 3) uint8; with `noise`, the step's
        `stray_pixels` random pixels (drawn from the environment's generator)."""
        if self._space is None:
            raise RuntimeError("camera_image() called before reset()")
        image = self.renderer.render(self._robot_pose, self._ball_xy, self._ball_radius)
        if noise and self.stray_pixels:
            rng = self.np_random
            h, w = image.shape[:2]
            image[rng.integers(h, size=self.stray_pixels), rng.integers(w, size=self.stray_pixels)] = rng.integers(
                256, size=(self.stray_pixels, 3), dtype=np.uint8
            )
        return image

    def observed_image(self) -> np.ndarray:
        """The camera image of the current observation: in the image modes the one the
        observation was made from (with its noise), else a noise-free rendering. Drawing from it
        never touches the environment's random generator, so rendering leaves a run unchanged."""
        if self.observation_mode != "geometric" and self._observed_image is not None:
            return self._observed_image
        return self.camera_image(noise=False)

    def _get_obs(self) -> np.ndarray:
        if self.observation_mode == "pixels":
            self._observed_image = self.camera_image()
            return self._observed_image.copy()
        if self.observation_mode == "image":
            self._observed_image = self.camera_image()
            detection = self.detector.detect(self._observed_image)
            ball, goal = detection.ball, detection.goal
        else:
            ball, goal = self.views()
        return self.features.read(ball, goal, self.np_random)

    def _get_info(self) -> dict[str, Any]:
        return {
            "robot_pose": self._robot_pose,
            "robot_speed": self._speed,
            "ball_position": self._ball_xy,
            "ball_velocity": self._ball_vxy,
            "ball_radius": self._ball_radius,
            "start": self._start_name,
            "elapsed_steps": self._elapsed_steps,
            "end_reason": self._end_reason,
        }

    # ------------------------------------------------------------------ rendering
    def render(self) -> np.ndarray | None:
        """`render_view` "scene": top-down picture of field, robot, camera cone, ball and goal, with
        the camera image inset; "camera": the camera image beside its detected image (Fig. 8)."""
        if self._space is None:
            raise RuntimeError("render() called before reset()")
        from issrl.envs.rendering import draw_detection, draw_scene

        frame = draw_scene(self) if self.render_view == "scene" else draw_detection(self)
        if self.render_mode == "rgb_array":
            return frame
        if self.render_mode == "human":
            if self._window is None:
                from issrl.envs.rendering import Window

                self._window = Window("issrl SoccerShoot-v0", self.metadata["render_fps"])
            self._window.show(frame)
        return None

    def close(self) -> None:
        if self._window is not None:
            self._window.close()
            self._window = None

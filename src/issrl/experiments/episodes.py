"""Recording one trial of a policy on the soccer task: paths, speeds and (optionally) frames and
the robot's camera views."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

__all__ = ["Episode", "record_episode"]


@dataclass
class Episode:
    """Ground truth of one trial, per step (index 0 is the start)."""

    robot: list[tuple[float, float, float]] = field(default_factory=list)
    ball: list[tuple[float, float]] = field(default_factory=list)
    speeds: list[float] = field(default_factory=list)
    frames: list[np.ndarray] = field(default_factory=list)
    camera: list[np.ndarray] = field(default_factory=list)
    """The robot's camera image per step, without stray pixels (when recorded)."""
    final_reward: float = 0.0
    end_reason: str | None = None

    @property
    def steps(self) -> int:
        return len(self.robot) - 1

    @property
    def goal(self) -> bool:
        return self.final_reward > 0.0


def record_episode(
    env: gym.Env,
    policy: Callable[[np.ndarray], int],
    seed: int,
    options: dict[str, Any] | None = None,
    record_frames: bool = False,
    record_camera: bool = False,
) -> Episode:
    """Play one trial from `env.reset(seed=seed, options=options)` with `policy(observation)`.

    The camera views are drawn without the stray pixels, which would take draws from the
    environment's generator and change the trial."""
    obs, info = env.reset(seed=seed, options=options)
    episode = Episode()

    def record(info: dict[str, Any]) -> None:
        episode.robot.append(info["robot_pose"])
        episode.ball.append(info["ball_position"])
        episode.speeds.append(info["robot_speed"])
        if record_frames:
            episode.frames.append(env.render())
        if record_camera:
            episode.camera.append(env.unwrapped.camera_image(noise=False))

    record(info)
    while True:
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        record(info)
        if terminated or truncated:
            episode.final_reward, episode.end_reason = float(reward), info["end_reason"]
            return episode

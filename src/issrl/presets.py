"""Named conditions of the soccer task (sections 6 and 7 of the paper).

"simulation" is the noise-free task of section 6 (the environment's defaults). "real-robot" is
section 7's condition as one preset: the five features read from the camera image by colour
detection (with stray pixels in the image), sensor noise on the features and missed detections,
noise on the motor commands, a command that acts one step late, and the real robot's 30 ms
sampling; its trials are 15 s (500 steps of 30 ms) and the paper's experiment is short (72 trials).
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "CONDITIONS", "REAL_ROBOT_AGENT_SETTINGS", "REAL_ROBOT_ENV_KWARGS", "REAL_ROBOT_MAX_EPISODE_STEPS", "REAL_ROBOT_TRIALS",
]

REAL_ROBOT_ENV_KWARGS: dict[str, Any] = {
    "observation_mode": "image",
    "stray_pixels": 40,
    "sensor_noise_std": (0.02, 0.01, 0.02, 0.01, 0.01),
    "missed_detection_prob": 0.03,
    "motor_noise_std": 0.1,
    "actuation_delay": True,
    "control_dt_s": 0.03,
}
"""Arguments of `SoccerShootEnv` for the real-robot condition (section 7)."""

REAL_ROBOT_AGENT_SETTINGS: dict[str, Any] = {"gradient_window": 20}
"""The learner's settings for the real-robot condition, over the soccer task's: a datum's gradient
fitted over 20 control steps (0.6 s), not one, and stored at their mean (`issrl.learner.gradients`).
Measured (README, "The real-robot condition"; `easy` starts, 72 trials, seeds 0-19): with the
condition's default learner `iss-persist-time` the last 20 trials scored 100 % with 2-4 states and a median
410 data (W = 10: 774); with `iss`, W = 10 scored 61.5 % against 42 % with the one-step
difference, and on seeds 0-9 W = 20 scored 59 % against W = 10's 81 %. The noise-free task does
without: there a 10-step window cost `iss` success (`easy`, 1,500 trials, 10 seeds: 84.9 %
against 92.3 %)."""

REAL_ROBOT_MAX_EPISODE_STEPS = 500
"""Time limit of a real-robot trial: 500 steps of 30 ms, 15 s as in the simulation."""

REAL_ROBOT_TRIALS = 72
"""Trials of the paper's real-robot experiment (Fig. 9: the state space after 72 trials)."""

CONDITIONS = ("simulation", "real-robot")

"""Named conditions of the soccer task (sections 6 and 7 of the paper).

"simulation" is the noise-free task of section 6 (the environment's defaults). "real-robot" is
section 7's condition as one preset: the five features read from the camera image by colour
detection (with stray pixels in the image), sensor noise on the features and missed detections,
noise on the motor commands, a command that acts one step late, and the real robot's 30 ms
sampling; its trials are 15 s (500 steps of 30 ms) and the paper's experiment is short (72 trials).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from issrl.learner.facts import TaskFacts

__all__ = [
    "CONDITIONS", "END_WINDOW", "REAL_ROBOT_ENV_KWARGS", "REAL_ROBOT_GRADIENT_WINDOW", "REAL_ROBOT_MAX_EPISODE_STEPS",
    "REAL_ROBOT_TRIALS", "SIMULATION_DT_S", "SOCCER_FACTS", "task_facts",
]

SIMULATION_DT_S = 1.0 / 30.0
"""The simulation's control step (`SoccerShootEnv`'s default `control_dt_s`)."""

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

SOCCER_FACTS: dict[str, Any] = {
    # A goal pays +1; kicking the ball out of play terminates the trial too.
    "success_when": "positive_reward",
    # 1 / typical range: visible positions span [-1, 1]; sizes mostly 0-0.3; the goal's
    # orientation mostly within +-0.05 rad (the bounds +-pi/2 would make it invisible).
    "feature_weights": (0.5, 4.0, 0.5, 4.0, 10.0),
    # The ball's and the goal's image positions read +-2 when lost (`issrl.envs.features`).
    "lost_position_features": (0, 2),
    "lost_position_threshold": 1.5,
}
"""What the learner is told of the soccer task in either condition, besides the time step and the
gradient window (`task_facts`)."""

REAL_ROBOT_GRADIENT_WINDOW = 20
"""Control steps (0.6 s) a datum's gradient is fitted over in the real-robot condition, whose noisy
30 ms samples make the one-step difference mostly noise (`issrl.learner.gradients`;
docs/research-log.md, "The real-robot condition")."""

REAL_ROBOT_MAX_EPISODE_STEPS = 500
"""Time limit of a real-robot trial: 500 steps of 30 ms, 15 s as in the simulation."""

REAL_ROBOT_TRIALS = 72
"""Trials of the paper's real-robot experiment (Fig. 9: the state space after 72 trials)."""

END_WINDOW = {"simulation": 200, "real-robot": 20}
"""Trials at a run's end whose success is its result: 200 of the simulation's 1,500, 20 of the
real robot's 72."""

CONDITIONS = ("simulation", "real-robot")


def task_facts(condition: str = "simulation", dt_s: float | None = None) -> TaskFacts:
    """The soccer task's facts in a condition (`CONDITIONS`): `SOCCER_FACTS`, the condition's
    control step (or `dt_s`) and, in the real-robot condition, `REAL_ROBOT_GRADIENT_WINDOW`.

    >>> task_facts("real-robot").dt_s, task_facts("real-robot").gradient_window
    (0.03, 20)
    """
    from issrl.learner.facts import TaskFacts

    if condition not in CONDITIONS:
        raise ValueError(f"condition={condition!r} is not one of {list(CONDITIONS)}")
    real = condition == "real-robot"
    step = dt_s if dt_s is not None else REAL_ROBOT_ENV_KWARGS["control_dt_s"] if real else SIMULATION_DT_S
    return TaskFacts(**SOCCER_FACTS, dt_s=step, gradient_window=REAL_ROBOT_GRADIENT_WINDOW if real else 1)

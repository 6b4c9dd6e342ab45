"""Calibration of the soccer task (DESIGN.md section 6): how hard is each start preset?

The task is calibrated, not guessed: the ground-truth scripted controller must score on `easy`
and `paper`, and the uniform-random policy must score a little on `paper` (zero would give a
learner nothing to learn from). This module measures both over seeded trials, and a third
reference: the constant "forward" policy, which tells how much of a preset one primitive solves.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass

import gymnasium as gym
import numpy as np

import issrl
from issrl.envs.car import Primitive
from issrl.envs.scripted import ScriptedShooter
from issrl.experiments.episodes import record_episode

__all__ = ["CalibrationRow", "POLICIES", "calibrate", "success_rate"]

Policy = Callable[[np.ndarray], int]


def _scripted(env: gym.Env, seed: int) -> Policy:
    return ScriptedShooter(env)


def _uniform_random(env: gym.Env, seed: int) -> Policy:
    rng = np.random.default_rng(seed)
    n = int(env.action_space.n)
    return lambda observation: int(rng.integers(n))


def _always_forward(env: gym.Env, seed: int) -> Policy:
    return lambda observation: int(Primitive.FORWARD)


POLICIES: dict[str, Callable[[gym.Env, int], Policy]] = {
    "scripted": _scripted,
    "random": _uniform_random,
    "forward": _always_forward,
}
"""Policy factories by name: each takes the environment and a seed."""


@dataclass(frozen=True)
class CalibrationRow:
    """Success of one policy on one start preset."""

    policy: str
    start: str
    trials: int
    successes: int
    median_steps: float

    @property
    def success_rate(self) -> float:
        return self.successes / self.trials


def success_rate(
    policy: str, start: str, trials: int, seed: int = 0, on_trial: Callable[[], None] | None = None
) -> CalibrationRow:
    """Run `trials` seeded trials (seeds seed, seed + 1, ...) of a named policy from a preset."""
    if policy not in POLICIES:
        raise ValueError(f"unknown policy {policy!r}; known: {sorted(POLICIES)}")
    if trials < 1:
        raise ValueError(f"trials={trials!r} must be at least 1")
    env = gym.make(issrl.SOCCER_ENV_ID)
    act = POLICIES[policy](env, seed)
    successes, lengths = 0, []
    for trial in range(trials):
        episode = record_episode(env, act, seed + trial, options={"start": start})
        successes += int(episode.goal)
        lengths.append(episode.steps)
        if on_trial is not None:
            on_trial()
    env.close()
    return CalibrationRow(policy, start, trials, successes, float(np.median(lengths)))


def calibrate(
    starts: Iterable[str], policies: Iterable[str], trials: int, seed: int = 0, on_trial: Callable[[], None] | None = None
) -> list[CalibrationRow]:
    """Success of every policy on every preset, as rows of a table."""
    return [success_rate(p, s, trials, seed, on_trial) for s in starts for p in policies]

"""Calibration of the soccer task (docs/design.md): how hard is each start preset?

The task is calibrated, not guessed: the ground-truth scripted controller must score on `easy`
and `paper`, and the uniform-random policy must score a little on `paper` (zero would give a
learner nothing to learn from). This module measures both over seeded trials, and the policies
that see only what the learner sees, the five features:

- "forward", the constant policy: how much of a preset one primitive solves;
- "reactive", the hand-written `FeatureController`: what a person programs from the features;
- "clone", the scripted shooter cloned onto the features (`issrl.experiments.cloning`).

The best of the feature-only policies on a preset is its *reactive ceiling*: a lower bound on
what a policy over the paper's states (regions of feature space, no memory) can reach there.
Evaluation seeds are `seed, seed + 1, ...`; the clone learns from seeds of its own
(`cloning.EXPERT_SEED_BASE` on) and the controller was designed on seeds 1000-1149.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from functools import partial

import gymnasium as gym
import numpy as np

import issrl
from issrl.envs.car import Primitive
from issrl.envs.reactive import FeatureController
from issrl.envs.scripted import ScriptedShooter
from issrl.envs.starts import ManoeuvreStart
from issrl.experiments.cloning import clone_scripted
from issrl.experiments.episodes import record_episode

__all__ = ["CLONE_TRIALS", "CalibrationRow", "FEATURE_POLICIES", "POLICIES", "calibrate", "reactive_ceiling", "success_rate"]

Policy = Callable[[np.ndarray], int]
Start = str | ManoeuvreStart

CLONE_TRIALS = 800
"""Expert trials the clone learns from: success stops rising by then (docs/environment.md,
"Calibration: is the task solvable", measured with `issrl calibrate --policy clone --clone-trials N`)."""


def _scripted(env: gym.Env, start: Start, seed: int) -> Policy:
    return ScriptedShooter(env)


def _uniform_random(env: gym.Env, start: Start, seed: int) -> Policy:
    rng = np.random.default_rng(seed)
    n = int(env.action_space.n)
    return lambda observation: int(rng.integers(n))


def _always_forward(env: gym.Env, start: Start, seed: int) -> Policy:
    return lambda observation: int(Primitive.FORWARD)


def _reactive(env: gym.Env, start: Start, seed: int) -> Policy:
    return FeatureController()


def _clone(env: gym.Env, start: Start, seed: int, trials: int = CLONE_TRIALS) -> Policy:
    return clone_scripted(start, trials, seed)


POLICIES: dict[str, Callable[[gym.Env, Start, int], Policy]] = {
    "scripted": _scripted,
    "random": _uniform_random,
    "forward": _always_forward,
    "reactive": _reactive,
    "clone": _clone,
}
"""Policy factories by name: each takes the environment, the start preset and a seed."""

FEATURE_POLICIES = ("random", "forward", "reactive", "clone")
"""The policies that see only the five features: the best of them is the reactive ceiling."""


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
    policy: str,
    start: Start,
    trials: int,
    seed: int = 0,
    on_trial: Callable[[], None] | None = None,
    clone_trials: int = CLONE_TRIALS,
) -> CalibrationRow:
    """Run `trials` seeded trials (seeds seed, seed + 1, ...) of a named policy from a preset.

    `clone_trials`: expert trials the "clone" policy learns from (ignored by the others).
    """
    if policy not in POLICIES:
        raise ValueError(f"unknown policy {policy!r}; known: {sorted(POLICIES)}")
    if trials < 1:
        raise ValueError(f"trials={trials!r} must be at least 1")
    if clone_trials < 1:
        raise ValueError(f"clone_trials={clone_trials!r} must be at least 1")
    env = gym.make(issrl.SOCCER_ENV_ID)
    factory = partial(_clone, trials=clone_trials) if policy == "clone" else POLICIES[policy]
    act = factory(env, start, seed)
    successes, lengths = 0, []
    for trial in range(trials):
        episode = record_episode(env, act, seed + trial, options={"start": start})
        successes += int(episode.goal)
        lengths.append(episode.steps)
        if on_trial is not None:
            on_trial()
    env.close()
    return CalibrationRow(policy, str(start), trials, successes, float(np.median(lengths)))


def calibrate(
    starts: Iterable[Start],
    policies: Iterable[str],
    trials: int,
    seed: int = 0,
    on_trial: Callable[[], None] | None = None,
    clone_trials: int = CLONE_TRIALS,
) -> list[CalibrationRow]:
    """Success of every policy on every preset, as rows of a table."""
    return [success_rate(p, s, trials, seed, on_trial, clone_trials) for s in starts for p in policies]


def reactive_ceiling(rows: Iterable[CalibrationRow]) -> dict[str, CalibrationRow]:
    """Per start, the feature-only policy row with the highest success (the reactive ceiling)."""
    best: dict[str, CalibrationRow] = {}
    for row in rows:
        if row.policy in FEATURE_POLICIES and (row.start not in best or row.success_rate > best[row.start].success_rate):
            best[row.start] = row
    return best

"""The ceiling of the comparison: the ground-truth scripted shooter, run trial by trial like a learner.

`issrl.envs.scripted.ScriptedShooter` reads the simulator's true poses (what no learner sees) and
learns nothing; its success rate over the same seeded trials is what the learners are measured
against ("end success as a fraction of the scripted ceiling").
"""

from __future__ import annotations

import gymnasium as gym

from issrl.agent import is_success
from issrl.baselines.trials import TrialLearner, TrialOutcome
from issrl.envs.scripted import ScriptedShooter

__all__ = ["ScriptedAgent"]


class ScriptedAgent(TrialLearner):
    """Runs `ScriptedShooter` on seeded trials; `size` is 0 (nothing is learned)."""

    def __init__(self, seed: int = 0) -> None:
        self.seed = seed
        self.trials_done_ = 0

    @property
    def size(self) -> int:
        return 0

    def _run_trial(self, env: gym.Env, reset_seed: int) -> TrialOutcome:
        shooter = ScriptedShooter(env)
        observation, _ = env.reset(seed=reset_seed)
        steps, env_return = 0, 0.0
        while True:
            observation, reward, terminated, truncated, _ = env.step(shooter(observation))
            steps += 1
            env_return += float(reward)
            if terminated or truncated:
                return TrialOutcome(is_success(terminated, float(reward), "positive_reward"), steps, env_return)

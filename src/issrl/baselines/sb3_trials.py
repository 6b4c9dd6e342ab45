"""Stable-Baselines3's algorithms trained for a number of trials (`pip install "issrl[dqn]"`).

An SB3 algorithm learns for a number of environment steps; a comparison gives every agent a number
of trials. `SeededTrials` wraps the task so that trial k resets with `issrl.seeding.trial_seed`
and the agent's reset options of trial k (the same starts as every other learner of a comparison),
logs each finished trial, and adds the failure reward; `SB3Agent.train` stops the algorithm after
the last trial of its budget. Torch runs on the CPU with one thread, so parallel seeds do not
compete for cores and a seed gives the same run. `issrl.baselines.dqn` and `issrl.baselines.ppo`
build their algorithms on it.
"""

from __future__ import annotations

import time
from abc import ABC, abstractmethod
from typing import Any

import gymnasium as gym

from issrl.seeding import trial_seed
from issrl.trials import Callback, ResetOptions, TrainingLog, budget, check_success_rule, is_success

__all__ = ["SB3Agent", "SeededTrials", "require_sb3"]


def require_sb3() -> Any:
    """The `stable_baselines3` and `torch` modules, or an ImportError naming the extra to install."""
    try:
        import stable_baselines3
        import torch
    except ImportError:
        raise ImportError(
            'the deep baselines (dqn, ppo) need Stable-Baselines3 and PyTorch: pip install "issrl[dqn]" '
            "(torch==2.13.0, the CPU build)"
        ) from None
    return stable_baselines3, torch


class SeededTrials(gym.Wrapper):
    """Resets trial k with trial_seed(seed, k) and the agent's reset options of trial k, logs each
    finished trial, adds the failure reward."""

    def __init__(self, env: gym.Env, agent: SB3Agent) -> None:
        super().__init__(env)
        self.agent = agent
        self.finished: list[dict[str, Any]] = []
        self._steps = 0
        self._return = 0.0
        self._started = time.perf_counter()

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        self._steps, self._return, self._started = 0, 0.0, time.perf_counter()
        trial = self.agent.trials_started_
        per_trial = self.agent.reset_options_
        if per_trial is not None:
            options = per_trial(trial)
        return self.env.reset(seed=trial_seed(self.agent.seed, trial), options=options)

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        observation, reward, terminated, truncated, info = self.env.step(action)
        self._steps += 1
        self._return += float(reward)
        success = is_success(terminated, truncated, float(reward), self._return, self.agent.success_when)
        if terminated or truncated:
            self.agent.trials_started_ += 1
            self.finished.append({
                "success": success, "steps": self._steps, "env_return": self._return,
                "wall_time_s": time.perf_counter() - self._started,
            })
        if terminated and not success:
            reward = float(reward) + self.agent.failure_reward
        return observation, float(reward), terminated, truncated, info


class SB3Agent(ABC):
    """A Stable-Baselines3 algorithm trained trial by trial, logging like `ISSAgent.train`.

    Subclasses build `model_` on `env_` (the `SeededTrials` wrapper) in their constructor, after
    `_start(env, seed, failure_reward, success_when)`, and say which network is learned
    (`_learned_parameters`).
    """

    size_unit = "parameters"

    def _start(self, env: gym.Env, seed: int, failure_reward: float, success_when: str) -> Any:
        """Set up the trial bookkeeping and the wrapper; the `stable_baselines3` module."""
        sb3, torch = require_sb3()
        self.seed = seed
        self.failure_reward = failure_reward
        self.success_when = check_success_rule(success_when)
        self.trials_started_ = 0
        self.trials_done_ = 0
        self.reset_options_: ResetOptions | None = None
        torch.set_num_threads(1)
        self.env_ = SeededTrials(env, self)
        return sb3

    def _quiet(self, sb3: Any) -> None:
        """A logger with no outputs: SB3's default makes an empty SB3-<time> folder in the system
        temporary directory at every `learn` call, one per trial budget, never removed."""
        self.model_.set_logger(sb3.common.logger.Logger(folder=None, output_formats=[]))

    @abstractmethod
    def _learned_parameters(self) -> Any:
        """The parameters of the network that is learned (not a target copy)."""

    @property
    def size(self) -> int:
        """Learned parameters of the network."""
        return int(sum(p.numel() for p in self._learned_parameters()))

    def act(self, observation: Any) -> int:
        """The greedy (deterministic) primitive of the policy."""
        action, _ = self.model_.predict(observation, deterministic=True)
        return int(action)

    def train(
        self, env: gym.Env | None = None, trials: int | None = None, callback: Callback | None = None,
        reset_options: ResetOptions | None = None, *, steps: int | None = None,
    ) -> TrainingLog:
        """Learn for `trials` more trials, or for trials until `steps` environment steps are done
        (the trial that reaches them runs to its end), on the environment given at construction.

        Args:
            env: must be None or the construction's environment (the agent keeps its own wrapper).
            trials: number of trials to run (or give `steps`).
            callback: called after each trial as callback(trial, row); False stops early.
            reset_options: the reset options of each trial by its number (None: none).
            steps: environment steps to run at least (or give `trials`).
        """
        from stable_baselines3.common.callbacks import BaseCallback

        if env is not None and env is not self.env_.env:
            raise ValueError(f"{type(self).__name__} trains on the environment it was built with")
        plan = budget(trials, steps)
        self.reset_options_ = reset_options
        log = TrainingLog()
        agent = self
        run = [0]  # steps of the trials finished in this call

        class _TrialBudget(BaseCallback):
            def _on_step(self) -> bool:
                stop = False
                while agent.env_.finished:
                    row = {"trial": agent.trials_done_, **agent.env_.finished.pop(0), "n_states": agent.size, "n_data": 0}
                    agent.trials_done_ += 1
                    run[0] += row["steps"]
                    log.append(row)
                    if callback is not None and callback(row["trial"], row) is False:
                        stop = True
                return not stop and plan.left(len(log), run[0])

        if plan.left(0, 0):
            self.model_.learn(total_timesteps=10**12, callback=_TrialBudget(), reset_num_timesteps=False)
        return log

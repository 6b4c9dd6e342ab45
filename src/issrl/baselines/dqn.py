"""The deep baseline: Stable-Baselines3's DQN on the per-step task (`pip install "issrl[dqn]"`).

DQN (Mnih et al., 2015) as Stable-Baselines3 implements it, trained for a number of trials rather
than of steps: a wrapper resets every trial with `issrl.seeding.trial_seed`, so DQN meets the same
starts as every other learner of a comparison, logs each trial, and stops learning after the last
one. Exploration falls linearly from `exploration_initial_eps` to `exploration_final_eps` over the
first `exploration_steps` environment steps (counted across `train` calls). Torch runs on the CPU
with one thread, so parallel seeds do not compete for cores and a seed gives the same run.
"""

from __future__ import annotations

import time
from typing import Any

import gymnasium as gym

from issrl.seeding import trial_seed
from issrl.trials import Callback, ResetOptions, TrainingLog, check_trials, check_success_rule, is_success

__all__ = ["DQNAgent", "DQN_HYPERPARAMETERS", "SOCCER_DQN", "require_sb3"]

SOCCER_DQN: dict[str, Any] = {
    "learning_rate": 1e-3,
    "buffer_size": 100_000,
    "learning_starts": 1_000,
    "batch_size": 64,
    "gamma": 0.99,
    "train_freq": 4,
    "gradient_steps": 1,
    "target_update_interval": 1_000,
    "exploration_steps": 50_000,
    "exploration_final_eps": 0.05,
    "net_arch": (64, 64),
    "failure_reward": -1.0,
}
"""DQN on the soccer task, chosen by hand, not by a search: the settings that learned the easy
starts of the project's first throwaway prototype (learning rate 1e-3, replay 100k, batch 64,
gamma 0.99, epsilon 1.0 -> 0.05 over about 45k steps), a 64-64 network for 5 features, a target
network updated every 1,000 steps, and the learner's failure penalty for kicking the ball out (-1)."""

DQN_HYPERPARAMETERS: dict[str, dict[str, Any]] = {
    "MountainCar-v0": {
        # rl-baselines3-zoo's dqn.yml (exploration_fraction 0.2 of its 120k steps).
        "learning_rate": 4e-3, "buffer_size": 10_000, "learning_starts": 1_000, "batch_size": 128, "gamma": 0.98,
        "train_freq": 16, "gradient_steps": 8, "target_update_interval": 600, "exploration_steps": 24_000,
        "exploration_final_eps": 0.07, "net_arch": (256, 256),
    },
    "Acrobot-v1": {
        # rl-baselines3-zoo's dqn.yml (exploration_fraction 0.12 of its 100k steps).
        "learning_rate": 6.3e-4, "buffer_size": 50_000, "learning_starts": 0, "batch_size": 128, "gamma": 0.99,
        "train_freq": 4, "gradient_steps": -1, "target_update_interval": 250, "exploration_steps": 12_000,
        "exploration_final_eps": 0.1, "net_arch": (256, 256),
    },
}
"""DQN settings of the gymnasium tasks, from the Stable-Baselines3 zoo's tuned hyperparameters."""


def require_sb3() -> Any:
    """The `stable_baselines3` and `torch` modules, or an ImportError naming the extra to install."""
    try:
        import stable_baselines3
        import torch
    except ImportError:
        raise ImportError(
            'the DQN baseline needs Stable-Baselines3 and PyTorch: pip install "issrl[dqn]" '
            "(torch==2.13.0, the CPU build)"
        ) from None
    return stable_baselines3, torch


class _SeededTrials(gym.Wrapper):
    """Resets trial k with trial_seed(seed, k) and the agent's reset options of trial k, logs each
    finished trial, adds the failure reward."""

    def __init__(self, env: gym.Env, agent: DQNAgent) -> None:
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
        success = is_success(terminated, float(reward), self.agent.success_when)
        if terminated or truncated:
            self.agent.trials_started_ += 1
            self.finished.append({
                "success": success, "steps": self._steps, "env_return": self._return,
                "wall_time_s": time.perf_counter() - self._started,
            })
        if terminated and not success:
            reward = float(reward) + self.agent.failure_reward
        return observation, float(reward), terminated, truncated, info


class DQNAgent:
    """Stable-Baselines3 DQN trained trial by trial, logging like `ISSAgent.train`.

    Args:
        env: the task (its spaces fix the network's input and output).
        seed: seed of DQN (network, replay sampling, exploration) and of each trial's reset.
        learning_rate, buffer_size, learning_starts, batch_size, gamma, train_freq,
            gradient_steps, target_update_interval, exploration_final_eps: DQN's own settings.
        exploration_steps: steps over which epsilon falls from `exploration_initial_eps`.
        net_arch: hidden layer widths of the Q network.
        failure_reward: added to the reward of a step that ends the trial without the goal.
        success_when: "positive_reward" or "terminated" (`issrl.trials.is_success`).
    """

    size_unit = "parameters"

    def __init__(
        self,
        env: gym.Env,
        seed: int = 0,
        learning_rate: float = 5e-4,
        buffer_size: int = 100_000,
        learning_starts: int = 1_000,
        batch_size: int = 64,
        gamma: float = 0.99,
        train_freq: int = 4,
        gradient_steps: int = 1,
        target_update_interval: int = 1_000,
        exploration_steps: int = 100_000,
        exploration_initial_eps: float = 1.0,
        exploration_final_eps: float = 0.05,
        net_arch: tuple[int, ...] = (64, 64),
        failure_reward: float = 0.0,
        success_when: str = "positive_reward",
    ) -> None:
        sb3, torch = require_sb3()
        if not isinstance(exploration_steps, int) or exploration_steps < 1:
            raise ValueError(f"exploration_steps={exploration_steps!r} must be a positive integer")
        self.seed = seed
        self.exploration_steps = exploration_steps
        self.exploration_initial_eps = exploration_initial_eps
        self.exploration_final_eps = exploration_final_eps
        self.failure_reward = failure_reward
        self.success_when = check_success_rule(success_when)
        self.trials_started_ = 0
        self.trials_done_ = 0
        self.reset_options_: ResetOptions | None = None
        torch.set_num_threads(1)
        self.env_ = _SeededTrials(env, self)
        self.model_ = sb3.DQN(
            "MlpPolicy", self.env_, learning_rate=learning_rate, buffer_size=buffer_size,
            learning_starts=learning_starts, batch_size=batch_size, gamma=gamma, train_freq=train_freq,
            gradient_steps=gradient_steps, target_update_interval=target_update_interval,
            exploration_initial_eps=exploration_initial_eps, exploration_final_eps=exploration_final_eps,
            policy_kwargs={"net_arch": list(net_arch)}, seed=seed, device="cpu", verbose=0,
        )
        # Epsilon by steps taken, not by the share of a step budget (DQN here runs for trials).
        self.model_.exploration_schedule = self._epsilon
        # A logger with no outputs: SB3's default makes an empty SB3-<time> folder in the system
        # temporary directory at every `learn` call, one per trial budget, never removed.
        self.model_.set_logger(sb3.common.logger.Logger(folder=None, output_formats=[]))

    def _epsilon(self, progress_remaining: float) -> float:
        fraction = min(1.0, self.model_.num_timesteps / self.exploration_steps)
        return self.exploration_initial_eps + fraction * (self.exploration_final_eps - self.exploration_initial_eps)

    @property
    def size(self) -> int:
        """Learned parameters of the Q network (the target network is a copy)."""
        return int(sum(p.numel() for p in self.model_.q_net.parameters()))

    def act(self, observation: Any) -> int:
        """The greedy primitive of the Q network."""
        action, _ = self.model_.predict(observation, deterministic=True)
        return int(action)

    def train(
        self, env: gym.Env | None = None, trials: int = 1, callback: Callback | None = None,
        reset_options: ResetOptions | None = None,
    ) -> TrainingLog:
        """Learn for `trials` more trials on the environment given at construction.

        Args:
            env: must be None or the construction's environment (DQN keeps its own wrapper).
            trials: number of trials to run.
            callback: called after each trial as callback(trial, row); False stops early.
            reset_options: the reset options of each trial by its number (None: none).
        """
        from stable_baselines3.common.callbacks import BaseCallback

        if env is not None and env is not self.env_.env:
            raise ValueError("DQNAgent trains on the environment it was built with")
        check_trials(trials)
        self.reset_options_ = reset_options
        log = TrainingLog()
        goal = self.trials_done_ + trials
        agent = self

        class _TrialBudget(BaseCallback):
            def _on_step(self) -> bool:
                stop = False
                while agent.env_.finished:
                    row = {"trial": agent.trials_done_, **agent.env_.finished.pop(0), "n_states": agent.size, "n_data": 0}
                    agent.trials_done_ += 1
                    log.append(row)
                    if callback is not None and callback(row["trial"], row) is False:
                        stop = True
                return not stop and agent.trials_done_ < goal

        if trials:
            self.model_.learn(total_timesteps=10**12, callback=_TrialBudget(), reset_num_timesteps=False)
        return log

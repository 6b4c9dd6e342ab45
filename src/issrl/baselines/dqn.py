"""The deep value baseline: Stable-Baselines3's DQN on the per-step task (`pip install "issrl[dqn]"`).

DQN (Mnih et al., 2015) as Stable-Baselines3 implements it, trained for a number of trials rather
than of steps (`issrl.baselines.sb3_trials`). Exploration falls linearly from
`exploration_initial_eps` to `exploration_final_eps` over the first `exploration_steps`
environment steps (counted across `train` calls).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym

from issrl.baselines.sb3_trials import SB3Agent, require_sb3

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
    "CartPole-v1": {
        # rl-baselines3-zoo's dqn.yml (exploration_fraction 0.16 of its 50k steps).
        "learning_rate": 2.3e-3, "buffer_size": 100_000, "learning_starts": 1_000, "batch_size": 64, "gamma": 0.99,
        "train_freq": 256, "gradient_steps": 128, "target_update_interval": 10, "exploration_steps": 8_000,
        "exploration_final_eps": 0.04, "net_arch": (256, 256),
    },
}
"""DQN settings of the gymnasium tasks, from the Stable-Baselines3 zoo's tuned hyperparameters (any
other task takes `DQNAgent`'s defaults)."""


class DQNAgent(SB3Agent):
    """Stable-Baselines3 DQN trained trial by trial, logging like `ISSAgent.train`.

    Args:
        env: the task (its spaces fix the network's input and output).
        seed: seed of DQN (network, replay sampling, exploration) and of each trial's reset.
        learning_rate, buffer_size, learning_starts, batch_size, gamma, train_freq,
            gradient_steps, target_update_interval, exploration_final_eps: DQN's own settings.
        exploration_steps: steps over which epsilon falls from `exploration_initial_eps`.
        net_arch: hidden layer widths of the Q network.
        failure_reward: added to the reward of a step that ends the trial without the goal.
        success_when: what makes a trial a success (`issrl.trials.is_success`).
    """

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
        if not isinstance(exploration_steps, int) or exploration_steps < 1:
            raise ValueError(f"exploration_steps={exploration_steps!r} must be a positive integer")
        self.exploration_steps = exploration_steps
        self.exploration_initial_eps = exploration_initial_eps
        self.exploration_final_eps = exploration_final_eps
        sb3 = self._start(env, seed, failure_reward, success_when)
        self.model_ = sb3.DQN(
            "MlpPolicy", self.env_, learning_rate=learning_rate, buffer_size=buffer_size,
            learning_starts=learning_starts, batch_size=batch_size, gamma=gamma, train_freq=train_freq,
            gradient_steps=gradient_steps, target_update_interval=target_update_interval,
            exploration_initial_eps=exploration_initial_eps, exploration_final_eps=exploration_final_eps,
            policy_kwargs={"net_arch": list(net_arch)}, seed=seed, device="cpu", verbose=0,
        )
        # Epsilon by steps taken, not by the share of a step budget (DQN here runs for trials).
        self.model_.exploration_schedule = self._epsilon
        self._quiet(sb3)

    def _epsilon(self, progress_remaining: float) -> float:
        fraction = min(1.0, self.model_.num_timesteps / self.exploration_steps)
        return self.exploration_initial_eps + fraction * (self.exploration_final_eps - self.exploration_initial_eps)

    def _learned_parameters(self) -> Any:
        """The Q network's (the target network is a copy)."""
        return self.model_.q_net.parameters()

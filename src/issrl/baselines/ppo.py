"""The deep policy-gradient baseline: Stable-Baselines3's PPO on the per-step task (`pip install "issrl[dqn]"`).

PPO (Schulman et al., 2017) as Stable-Baselines3 implements it, with its documented defaults (a
rollout of 2,048 steps, 10 epochs of minibatches of 64, learning rate 3e-4, gamma 0.99, GAE
lambda 0.95, clip range 0.2, a 64-64 network), untuned on every task: the first thing a user of
discrete-action RL tries. It is trained for a number of trials rather than of steps
(`issrl.baselines.sb3_trials`), one environment, on the CPU.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym

from issrl.baselines.sb3_trials import SB3Agent

__all__ = ["PPOAgent"]


class PPOAgent(SB3Agent):
    """Stable-Baselines3 PPO trained trial by trial, logging like `ISSAgent.train`.

    Args:
        env: the task (its spaces fix the network's input and output).
        seed: seed of PPO (networks, minibatches, sampled actions) and of each trial's reset.
        learning_rate, n_steps, batch_size, n_epochs, gamma, gae_lambda, clip_range, ent_coef:
            PPO's own settings (Stable-Baselines3's defaults).
        net_arch: hidden layer widths of the policy and value networks.
        failure_reward: added to the reward of a step that ends the trial without the goal.
        success_when: what makes a trial a success (`issrl.trials.is_success`).
    """

    def __init__(
        self,
        env: gym.Env,
        seed: int = 0,
        learning_rate: float = 3e-4,
        n_steps: int = 2048,
        batch_size: int = 64,
        n_epochs: int = 10,
        gamma: float = 0.99,
        gae_lambda: float = 0.95,
        clip_range: float = 0.2,
        ent_coef: float = 0.0,
        net_arch: tuple[int, ...] = (64, 64),
        failure_reward: float = 0.0,
        success_when: str = "positive_reward",
    ) -> None:
        sb3 = self._start(env, seed, failure_reward, success_when)
        self.model_ = sb3.PPO(
            "MlpPolicy", self.env_, learning_rate=learning_rate, n_steps=n_steps, batch_size=batch_size,
            n_epochs=n_epochs, gamma=gamma, gae_lambda=gae_lambda, clip_range=clip_range, ent_coef=ent_coef,
            policy_kwargs={"net_arch": list(net_arch)}, seed=seed, device="cpu", verbose=0,
        )
        self._quiet(sb3)

    def _learned_parameters(self) -> Any:
        """The policy's and the value function's (one module in Stable-Baselines3)."""
        return self.model_.policy.parameters()

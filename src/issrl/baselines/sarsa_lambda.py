"""Linear Sarsa(lambda) over tile-coded features: the CMAC learner of the paper's refs. 6-8.

Sutton & Barto (2018), section 12.7, with binary features and replacing traces: q(s, a) is the sum
of the weights of the `tilings` active features of s for action a; after each step
delta = r + gamma q(s', a') - q(s, a) (r - q(s, a) when s' is terminal; a truncated trial
bootstraps), w += alpha delta z, and the traces z decay by gamma lambda. Actions are primitives,
one per control step, chosen epsilon-greedily. Traces below `trace_cutoff` are dropped, so a step
costs O(active traces), not O(weights).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from issrl.baselines.tile_coding import TileCoder
from issrl.trials import TrialLearner, TrialOutcome, check_success_rule, epsilon_greedy, greedy, is_success

__all__ = ["SarsaLambdaAgent"]


class SarsaLambdaAgent(TrialLearner):
    """Sarsa(lambda) with a linear function of tile-coded features, per-step primitives.

    Args:
        coder: the tile coder of the observations.
        action_space: the primitives, a `Discrete` space.
        seed: seed of the agent's random generator and of each trial's reset.
        step_size: alpha x tilings (the step size per active feature is step_size / tilings).
        gamma, lam: discount per step and trace decay.
        epsilon: share of random primitives.
        initial_value: every weight's start, so q starts at initial_value x tilings.
        failure_reward: added to the reward of a step that ends the trial without the goal (the
            soccer task's ball out of play pays 0 otherwise).
        trace_cutoff: traces smaller than this are dropped.
        success_when: what makes a trial a success (`issrl.trials.is_success`).
    """

    size_unit = "parameters"

    def __init__(
        self,
        coder: TileCoder,
        action_space: gym.Space,
        seed: int = 0,
        step_size: float = 0.5,
        gamma: float = 0.99,
        lam: float = 0.9,
        epsilon: float = 0.05,
        initial_value: float = 0.0,
        failure_reward: float = 0.0,
        trace_cutoff: float = 1e-3,
        success_when: str = "positive_reward",
    ) -> None:
        if not isinstance(action_space, spaces.Discrete):
            raise TypeError(f"action_space must be gymnasium.spaces.Discrete, got {action_space!r}")
        for name, value in (("gamma", gamma), ("lam", lam), ("epsilon", epsilon), ("trace_cutoff", trace_cutoff)):
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"{name}={value!r} must lie in [0, 1]")
        if not step_size > 0.0:
            raise ValueError(f"step_size={step_size!r} must be positive")
        self.coder = coder
        self.action_space = action_space
        self.seed = seed
        self.step_size = step_size
        self.gamma = gamma
        self.lam = lam
        self.epsilon = epsilon
        self.initial_value = initial_value
        self.failure_reward = failure_reward
        self.trace_cutoff = trace_cutoff
        self.success_when = check_success_rule(success_when)
        self.rng_ = np.random.default_rng(seed)
        self.weights_ = np.full((int(action_space.n), coder.n_features), float(initial_value))
        self.trials_done_ = 0

    resumable = True

    @property
    def size(self) -> int:
        """Learned parameters: one weight per feature and primitive."""
        return int(self.weights_.size)

    def learned_state(self) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """The weights, the random generator and the trials done (traces end with each trial)."""
        return {"weights": self.weights_.copy()}, {"rng_state": self.rng_.bit_generator.state, "trials_done": self.trials_done_}

    def restore_learned_state(self, arrays: dict[str, np.ndarray], document: dict[str, Any]) -> None:
        weights = np.asarray(arrays["weights"], dtype=np.float64)
        if weights.shape != self.weights_.shape:
            raise ValueError(f"saved weights of shape {weights.shape} do not fit this learner's {self.weights_.shape}")
        self.weights_ = weights.copy()
        self.rng_.bit_generator.state = document["rng_state"]
        self.trials_done_ = int(document["trials_done"])

    def values(self, features: np.ndarray) -> np.ndarray:
        """q(s, a) of every primitive for the active features of s."""
        return self.weights_[:, features].sum(axis=1)

    def _choose(self, features: np.ndarray) -> tuple[int, float]:
        values = self.values(features)
        action = epsilon_greedy(values, self.epsilon, self.rng_)
        return action, float(values[action])

    def act(self, observation: np.ndarray) -> int:
        """The greedy primitive (ties broken at random)."""
        return greedy(self.values(self.coder.active(observation)), self.rng_)

    def _run_trial(self, env: gym.Env, reset_seed: int, options: dict[str, Any] | None) -> TrialOutcome:
        observation, _ = env.reset(seed=reset_seed, options=options)
        alpha = self.step_size / self.coder.tilings
        flat = self.weights_.reshape(-1)
        n_features = self.coder.n_features
        features = self.coder.active(observation)
        action, value = self._choose(features)
        trace_index = np.empty(0, dtype=np.int64)
        trace_value = np.empty(0)
        steps, env_return = 0, 0.0
        while True:
            observation, reward, terminated, truncated, _ = env.step(action)
            steps += 1
            env_return += float(reward)
            success = is_success(terminated, truncated, float(reward), env_return, self.success_when)
            r = float(reward) + (self.failure_reward if terminated and not success else 0.0)
            # Replacing traces: the taken action's features get trace 1.
            current = action * n_features + features
            keep = ~np.isin(trace_index, current)
            trace_index = np.concatenate([trace_index[keep], current])
            trace_value = np.concatenate([trace_value[keep], np.ones(len(current))])
            delta = r - value
            if not terminated:
                features = self.coder.active(observation)
                action, value = self._choose(features)
                delta += self.gamma * value
            flat[trace_index] += alpha * delta * trace_value
            if terminated or truncated:
                return TrialOutcome(success, steps, env_return)
            # The chosen action's value changed with the weights it shares with the traces.
            value = float(flat[action * n_features + features].sum())
            trace_value *= self.gamma * self.lam
            alive = trace_value >= self.trace_cutoff
            trace_index, trace_value = trace_index[alive], trace_value[alive]

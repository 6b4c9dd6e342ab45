"""Q-learning over a fixed state space with the predecessor's macro actions (Asada et al., 1995).

The tabular baselines of the comparison (`Grid319`, `UniformGrid`): the state is the cell of the
current features; an action is one primitive repeated until the state changes (or
`max_macro_steps` pass, or the trial ends), as in the paper's section 4.1; eq. 1 updates once per
action with the paper's rewards (section 6). Only the state space differs from the paper's learner
in its "primitive" action mode, so the comparison isolates the segmentation.
"""

from __future__ import annotations

from typing import Protocol

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from issrl.agent import check_success_rule, is_success, q_learning_update
from issrl.baselines.trials import TrialLearner, TrialOutcome, epsilon_greedy, greedy

__all__ = ["MacroQAgent", "StateSpace"]


class StateSpace(Protocol):
    """A fixed partition of the observations: `state(observation)` in `range(n_states)`."""

    @property
    def n_states(self) -> int: ...

    def state(self, observation: np.ndarray) -> int: ...


class MacroQAgent(TrialLearner):
    """Tabular Q-learning (eq. 1) with primitive-until-the-state-changes actions.

    Args:
        states: the fixed state space (`Grid319`, `UniformGrid`, or any `StateSpace`).
        action_space: the primitives, a `Discrete` space.
        seed: seed of the agent's random generator and of each trial's reset.
        alpha, gamma, epsilon: eq. 1's learning rate and discount (per action), and the share of
            random actions.
        goal_reward, action_reward, failure_reward: reward of an action that reaches the goal,
            of any other action, and of one that ends the trial without the goal (None:
            `action_reward`, as the paper).
        max_macro_steps: an action that has not changed the state after this many steps ends.
        success_when: "positive_reward" or "terminated" (`issrl.agent.is_success`).
    """

    def __init__(
        self,
        states: StateSpace,
        action_space: gym.Space,
        seed: int = 0,
        alpha: float = 0.25,
        gamma: float = 0.95,
        epsilon: float = 0.1,
        goal_reward: float = 1.0,
        action_reward: float = -0.1,
        failure_reward: float | None = -1.0,
        max_macro_steps: int = 60,
        success_when: str = "positive_reward",
    ) -> None:
        if not isinstance(action_space, spaces.Discrete):
            raise TypeError(f"action_space must be gymnasium.spaces.Discrete, got {action_space!r}")
        for name, value in (("alpha", alpha), ("gamma", gamma), ("epsilon", epsilon)):
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"{name}={value!r} must lie in [0, 1]")
        if not isinstance(max_macro_steps, int) or max_macro_steps < 1:
            raise ValueError(f"max_macro_steps={max_macro_steps!r} must be a positive integer")
        self.states = states
        self.action_space = action_space
        self.seed = seed
        self.alpha = alpha
        self.gamma = gamma
        self.epsilon = epsilon
        self.goal_reward = goal_reward
        self.action_reward = action_reward
        self.failure_reward = failure_reward
        self.max_macro_steps = max_macro_steps
        self.success_when = check_success_rule(success_when)
        self.rng_ = np.random.default_rng(seed)
        self.q_ = np.zeros((states.n_states, int(action_space.n)))
        self.visited_ = np.zeros(states.n_states, dtype=bool)
        self.trials_done_ = 0

    @property
    def size(self) -> int:
        """States visited so far (of `states.n_states`)."""
        return int(self.visited_.sum())

    def _choose(self, state: int) -> int:
        return epsilon_greedy(self.q_[state], self.epsilon, self.rng_)

    def _reward(self, success: bool, terminated: bool) -> float:
        if success:
            return self.goal_reward
        if terminated and self.failure_reward is not None:
            return self.failure_reward
        return self.action_reward

    def act(self, observation: np.ndarray) -> int:
        """The greedy primitive of the observation's state (ties broken at random)."""
        return greedy(self.q_[self.states.state(observation)], self.rng_)

    def _run_trial(self, env: gym.Env, reset_seed: int) -> TrialOutcome:
        observation, _ = env.reset(seed=reset_seed)
        state = self.states.state(observation)
        self.visited_[state] = True
        action, held, steps, env_return = self._choose(state), 0, 0, 0.0
        while True:
            observation, reward, terminated, truncated, _ = env.step(action)
            steps += 1
            held += 1
            env_return += float(reward)
            next_state = self.states.state(observation)
            self.visited_[next_state] = True
            success = is_success(terminated, float(reward), self.success_when)
            if next_state != state or terminated or truncated or held >= self.max_macro_steps:
                self.q_[state, action] = q_learning_update(
                    self.q_[state, action], self._reward(success, terminated), float(self.q_[next_state].max()),
                    self.alpha, self.gamma, terminal=terminated,
                )
                if terminated or truncated:
                    return TrialOutcome(success, steps, env_return)
                state, action, held = next_state, self._choose(next_state), 0

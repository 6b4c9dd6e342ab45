"""What an action earns and how the future is discounted: eq. 1's r and gamma (sections 2, 6).

Three schemes, each a small frozen dataclass, so that a rule between rewards and discounting is a
type rather than a check between fields:

- `EnvRewards`, the default: the environment's own rewards, summed over the control steps of an
  action and discounted per step (gamma^k for an action of k steps), so that the learner
  maximises the task's return as any Gymnasium agent does;
- `PaperRewards`, section 6 as written: +1 when the action reaches the goal, -0.1 for any other
  action, and eq. 1's gamma once per action however long it lasted;
- `TimeRewards`, beyond the paper (semi-Markov Q-learning): gamma once per control step and a cost
  for every control step an action lasts, so that endless acting is worth -c / (1 - gamma) however
  often the state changes and the values do not depend on how the states cut the actions
  (docs/research-log.md, "Actions that outlast the step cap").

The paper's two pay `goal` for an action that reaches the goal and `failure` for one that ends the
trial otherwise (the soccer task's ball out of play), whatever the environment pays: they suit a
task whose termination is its goal. What counts as the goal is the task's
(`issrl.learner.facts.TaskFacts.success_when`). Each scheme's `reward` is given whether the action
reached the goal, whether it ended the trial, and the environment's rewards of its control steps.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from issrl.learner.checks import check_finite, check_non_negative, check_range

__all__ = ["REWARD_SCHEMES", "EnvRewards", "PaperRewards", "Rewards", "TimeRewards", "action_returns"]


@dataclass(frozen=True)
class EnvRewards:
    """The environment's rewards, discounted per control step within and after an action."""

    scheme: ClassVar[str] = "env"

    gamma: float = 0.99
    """Discount per control step: an action of k steps is discounted by gamma**k."""
    per_action: bool = False
    """PROBE: gamma once per action, rewards summed undiscounted within it."""

    def __post_init__(self) -> None:
        check_range("gamma", self.gamma, 0.0, 1.0)

    def reward(self, success: bool, terminated: bool, earned: Sequence[float]) -> float:
        """r_0 + gamma r_1 + ... + gamma^(k-1) r_(k-1) over the action's k control steps.

        >>> EnvRewards(gamma=0.5).reward(False, False, [1.0, 1.0, 4.0])  # 1 + 0.5 + 0.25 x 4
        2.5
        """
        if self.per_action:
            return float(sum(earned))
        total, weight = 0.0, 1.0
        for r in earned:
            total += weight * r
            weight *= self.gamma
        return total

    def discount(self, steps: int) -> float:
        """gamma**steps: the discount of an action of `steps` control steps."""
        return self.gamma if self.per_action else self.gamma**steps


@dataclass(frozen=True)
class PaperRewards:
    """Section 6's rewards, with eq. 1's discount once per action."""

    scheme: ClassVar[str] = "paper"

    gamma: float = 0.9
    """Discount of eq. 1, once per action (macro action)."""
    goal: float = 1.0
    """Reward of an action that reaches the goal."""
    action: float = -0.1
    """Reward of every other action."""
    failure: float | None = None
    """Reward of an action that ends the trial without the goal; None: `action`, the paper's
    "otherwise" (which makes failing cheaper than going on)."""

    def __post_init__(self) -> None:
        check_range("gamma", self.gamma, 0.0, 1.0)
        for name in ("goal", "action"):
            check_finite(name, getattr(self, name))
        if self.failure is not None:
            check_finite("failure", self.failure, " or None")

    def reward(self, success: bool, terminated: bool, earned: Sequence[float]) -> float:
        """The reward of an action that reached the goal, ended the trial otherwise, or neither
        (what the environment paid, `earned`, aside).

        >>> PaperRewards().reward(False, True, [0.0]), PaperRewards(failure=-1.0).reward(False, True, [0.0])
        (-0.1, -1.0)
        """
        if success:
            return self.goal
        if terminated:
            return self.action if self.failure is None else self.failure
        return self.action

    def discount(self, steps: int) -> float:
        """Eq. 1's gamma for an action of `steps` control steps: once per action."""
        return self.gamma


@dataclass(frozen=True)
class TimeRewards:
    """Rewards per control step: a cost for every step, gamma per step (beyond the paper)."""

    scheme: ClassVar[str] = "time"

    gamma: float = 0.995
    """Discount per control step: an action of k steps is discounted by gamma**k."""
    goal: float = 1.0
    """Reward of an action that reaches the goal."""
    failure: float = -1.0
    """Reward of an action that ends the trial without the goal."""
    step_cost: float = 0.01
    """Cost of every control step an action lasts, discounted within it: c (1 + gamma + ... +
    gamma^(k-1)) for k steps."""

    def __post_init__(self) -> None:
        check_range("gamma", self.gamma, 0.0, 1.0)
        for name in ("goal", "failure"):
            check_finite(name, getattr(self, name))
        check_non_negative("step_cost", self.step_cost)

    def reward(self, success: bool, terminated: bool, earned: Sequence[float]) -> float:
        """The reward of an action of k = len(earned) control steps: the goal's or the failure's,
        if it ended the trial, less the discounted cost of its steps (what the environment paid
        aside).

        >>> round(TimeRewards(gamma=0.5, step_cost=0.1).reward(True, True, [0.0, 1.0]), 10)  # 1 - 0.1 (1 + 0.5)
        0.85
        """
        steps = len(earned)
        reward = self.goal if success else self.failure if terminated else 0.0
        gamma = self.gamma
        reward -= self.step_cost * (steps if gamma == 1.0 else (1.0 - gamma**steps) / (1.0 - gamma))
        return reward

    def discount(self, steps: int) -> float:
        """gamma**steps: the discount of an action of `steps` control steps."""
        return self.gamma**steps


Rewards = EnvRewards | PaperRewards | TimeRewards
"""Any scheme."""

REWARD_SCHEMES: dict[str, type[EnvRewards] | type[PaperRewards] | type[TimeRewards]] = {
    EnvRewards.scheme: EnvRewards, PaperRewards.scheme: PaperRewards, TimeRewards.scheme: TimeRewards,
}
"""The schemes by the name a configuration file gives them."""


def action_returns(rewards: Sequence[float], discounts: Sequence[float], terminated: bool) -> list[float]:
    """The discounted return from each action of a trial on, G_k = r_k + gamma_k G_(k+1).

    After a terminal action G is 0. A trial cut by the time limit did not end there: its tail is
    valued as endless acting at the trial's mean reward and mean discount per action, r_mean / (1
    - gamma_mean), not 0, which would make the last actions of every cut trial look as good as
    nearly reaching the goal (docs/research-log.md, "Returns of trials cut by the time limit");
    with gamma_mean = 1 the tail has no finite value and is 0.

    >>> [round(g, 10) for g in action_returns([-0.1, -0.1], [0.5, 0.5], terminated=False)]  # tail -0.2
    [-0.2, -0.2]
    """
    value = 0.0
    mean_gamma = float(np.mean(discounts)) if len(discounts) else 1.0
    if mean_gamma < 1.0 and not terminated:
        value = float(np.mean(rewards) / (1.0 - mean_gamma))
    found = [0.0] * len(rewards)
    for k in range(len(rewards) - 1, -1, -1):
        value = rewards[k] + discounts[k] * value
        found[k] = value
    return found

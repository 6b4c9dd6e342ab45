"""Racing coordinate search over the deterministic policies of a fixed state space (beyond the paper).

An instrument beside the swap experiments of `research.diagnosis`, which run Q-learning over
fixed states. Over aliased states Q-learning need not settle on the best memoryless policy, even where
the states can express it (Singh, Jaakkola and Jordan, 1994); over the reactive shooter's states on
`paper` starts it settles near 0.6 of the ceiling (docs/research-log.md, "Over the reactive states the values settle
below the reactive policy"). This search compares whole policies by their trials' successes instead of
learning values.

A policy holds one action per state, taken for as long as the state lasts (the learner's macro action
over a fixed partition). It starts with action 0 everywhere. Each round takes the next state seen so far
(in index order, round robin) and races its actions:
every action still in the race is tried, as that state's action in the current policy, on the same batch
of `batch` fresh starts; after each batch the better half of the challengers (rounded down, at least one)
stays beside the incumbent, which always stays; when one challenger is left, it and the incumbent play
one more batch, and the challenger replaces the incumbent if its success share over all its batches is
higher. The halving does not depend on the outcomes, so a round's length is known before it starts (65
trials for 7 actions in batches of 5); a round starts only if it ends within `search_trials`, and the
policy is kept for the trials after the search.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np

from issrl.trials import check_success_rule, is_success

__all__ = ["RacingSearch"]


@dataclass
class RacingSearch:
    """Racing coordinate search over the policies of `n_states` states and `n_actions` actions.

    Args:
        state_of: `state_of(observation) -> state index` in `range(n_states)` (e.g.
            `ControllerPartition(FeatureController(), 7).state`).
        n_states: number of states.
        n_actions: number of actions (the environment's Discrete actions).
        batch: fresh starts per race batch, shared by every action in the race.
        search_trials: the trials the search may use; the rest of a run keeps the policy.
        seed: seeds the one generator that draws every trial's start.
        success_when: what counts as a success (`issrl.trials.SUCCESS_RULES`).
    """

    state_of: Callable[[np.ndarray], int]
    n_states: int
    n_actions: int
    batch: int = 5
    search_trials: int = 1300
    seed: int = 0
    success_when: str = "positive_reward"
    policy_: np.ndarray = field(init=False, repr=False)
    seen_: np.ndarray = field(init=False, repr=False)
    rounds_: int = field(init=False, default=0)

    def __post_init__(self) -> None:
        for name in ("n_states", "n_actions", "batch"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name}={getattr(self, name)} must be at least 1")
        if self.search_trials < 0:
            raise ValueError(f"search_trials={self.search_trials} must not be negative")
        check_success_rule(self.success_when)
        self.policy_ = np.zeros(self.n_states, dtype=np.int64)
        self.seen_ = np.zeros(self.n_states, dtype=bool)
        self._rng = np.random.default_rng(self.seed)

    def run_trial(self, env: gym.Env, policy: np.ndarray, reset_seed: int) -> bool:
        """One trial of `policy` from the start `reset_seed`; whether it succeeded. Marks the states seen."""
        obs, _ = env.reset(seed=int(reset_seed))
        episode_return = 0.0
        while True:
            state = int(self.state_of(np.asarray(obs, dtype=np.float64)))
            self.seen_[state] = True
            obs, reward, terminated, truncated, _ = env.step(int(policy[state]))
            episode_return += float(reward)
            if terminated or truncated:
                return is_success(terminated, truncated, float(reward), episode_return, self.success_when)

    def _race_sizes(self) -> list[int]:
        """How many challengers are in the race at each batch of a round (the incumbent besides)."""
        sizes = [self.n_actions - 1]
        while sizes[-1] > 1:
            sizes.append(max(1, sizes[-1] // 2))
        return sizes

    def round_trials(self) -> int:
        """The trials one round takes: every batch scores the incumbent and the challengers left.

        >>> RacingSearch(lambda s: 0, n_states=1, n_actions=7, batch=5).round_trials()  # 6, 3, 1 challengers
        65
        """
        return self.batch * sum(1 + size for size in self._race_sizes())

    def _race(self, env: gym.Env, state: int, outcomes: list[bool]) -> None:
        """One round: race the actions of `state` and keep the winner, as the module docstring says."""
        incumbent = int(self.policy_[state])
        challengers = [a for a in range(self.n_actions) if a != incumbent]
        wins = np.zeros(self.n_actions)
        tries = np.zeros(self.n_actions)
        for size in self._race_sizes():
            # The better half stays; a stable sort keeps the lower action first on a tie.
            challengers = sorted(challengers, key=lambda a: -wins[a] / max(tries[a], 1.0))[:size]
            starts = self._rng.integers(0, 2**31, size=self.batch)
            for action in [incumbent, *challengers]:
                policy = self.policy_.copy()
                policy[state] = action
                results = [self.run_trial(env, policy, s) for s in starts]
                outcomes.extend(results)
                wins[action] += sum(results)
                tries[action] += self.batch
        if challengers and wins[challengers[0]] / tries[challengers[0]] > wins[incumbent] / tries[incumbent]:
            self.policy_[state] = challengers[0]

    def train(self, env: gym.Env, trials: int) -> np.ndarray:
        """Run `trials` trials (searching, then keeping the policy); the success of each, in order."""
        if trials < 1:
            raise ValueError(f"trials={trials} must be at least 1")
        budget, cost = min(trials, self.search_trials), self.round_trials()
        outcomes: list[bool] = []
        while len(outcomes) < trials:
            seen = np.flatnonzero(self.seen_)
            if len(seen) and len(outcomes) + cost <= budget:
                self._race(env, int(seen[self.rounds_ % len(seen)]), outcomes)
                self.rounds_ += 1
            else:  # nothing seen yet (one trial shows where the policy goes), or the search is over
                outcomes.append(self.run_trial(env, self.policy_, int(self._rng.integers(0, 2**31))))
        return np.array(outcomes, dtype=bool)

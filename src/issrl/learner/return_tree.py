"""Probe, not for main: states that grow from the first trial as each cell's own record supports a cut.

A binary tree of axis cuts whose leaves are the states. Every control step is recorded in its
leaf with its return to the end of its trial (`step_returns`, the learner's rewards per control
step). At the end of a trial, each leaf whose record has grown by `ISS_TREE_GROW` (default 2)
times since it was last rated is rated for one cut (`supported_cuts` on its own steps with two
cells, the criterion `ISS_TREE_CRIT`: "fit", "gain", or "needed", the default grid's "fit" less a cut
`needed_cuts` drops at `ISS_TREE_KEEPT` (1), at `ISS_TREE_MINT` standard errors over the folds of whole
trials); a supported cut splits it, its record is shared out by the cut (`ISS_TREE_INHERIT=0`:
dropped) and both halves keep the leaf's values (eq. 3-4 with each half all of the old state),
`ISS_TREE_CARRY=0`: start afresh. `ISS_TREE_MAX` bounds the leaves (50), `ISS_TREE_MIN` the steps
a leaf needs before it is rated (100). `ISS_TREE_SIDES=1` starts with the lost objects' sides cut.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from issrl.learner.rewards import Rewards, TimeRewards
from issrl.learner.states import BuildContext, Cells, FinishedTrial
from issrl.segmentation.cut_support import RecordedSteps, needed_cuts, step_returns, supported_cuts

__all__ = ["ReturnTree", "ReturnTreeConfig"]


def _env(name: str, default: str) -> str:
    return os.environ.get(name, default)


@dataclass(frozen=True)
class ReturnTreeConfig:
    strategy: ClassVar[str] = "return-tree"
    local_models: ClassVar[bool] = False
    saved: ClassVar[bool] = True

    def check_with(self, rewards: Rewards) -> None:
        if not isinstance(rewards, TimeRewards):
            raise ValueError(f"states.strategy='return-tree' needs values.rewards.scheme='time', not {rewards.scheme!r}")

    def to_dict(self) -> dict[str, Any]:
        return {"strategy": self.strategy}

    def build(self, context: BuildContext) -> ReturnTree:
        rewards = context.rewards
        assert isinstance(rewards, TimeRewards)
        return ReturnTree(context.dim, context.n_primitives, rewards, context.facts.lost_position_features)


class ReturnTree(Cells):
    def __init__(self, dim: int, n_primitives: int, rewards: TimeRewards, sides: tuple[int, ...] = ()) -> None:
        self.dim, self.n_primitives, self.rewards = dim, n_primitives, rewards
        self.criterion = _env("ISS_TREE_CRIT", "gain")
        self.min_t = float(_env("ISS_TREE_MINT", "3"))
        self.keep_t = float(_env("ISS_TREE_KEEPT", "1"))
        self.grow = float(_env("ISS_TREE_GROW", "2"))
        self.inherit = _env("ISS_TREE_INHERIT", "1") == "1"
        self.carry = _env("ISS_TREE_CARRY", "1") == "1"
        self.max_leaves = int(_env("ISS_TREE_MAX", "50"))
        self.min_steps = int(_env("ISS_TREE_MIN", "100"))
        self.window = int(_env("ISS_TREE_WINDOW", "0"))
        self.target = _env("ISS_TREE_TARGET", "mc")
        self.q_source: Any = None  # the learner's QValues, set by the probe's scripts for ISS_TREE_TARGET=td
        self.print = _env("ISS_TREE_PRINT", "0") == "1"
        self.lo = np.full((1, dim), -np.inf)
        self.hi = np.full((1, dim), np.inf)
        self.rated_at = [0]
        self.visited = np.zeros(1, dtype=bool)
        self.trials = 0
        self._points: list[np.ndarray] = []
        self._primitives: list[int] = []
        self._trial_of: list[int] = []
        self._returns: list[float] = []
        self._open = 0
        self._pending: np.ndarray | None = None
        if _env("ISS_TREE_SIDES", "0") == "1":
            for k in sides:
                for leaf in range(self.n_states):
                    self._split(leaf, k, 0.0)
            self._pending = None

    @property
    def n_states(self) -> int:
        return len(self.lo)

    def classify(self, s: np.ndarray) -> int:
        s = np.asarray(s, dtype=np.float64)
        inside = np.all((s > self.lo) & (s <= self.hi), axis=1)
        return int(np.argmax(inside))

    def classify_many(self, points: np.ndarray) -> np.ndarray:
        points = np.asarray(points, dtype=np.float64).reshape(-1, self.dim)
        out = np.zeros(len(points), dtype=np.int64)
        for leaf in range(self.n_states):
            inside = np.all((points > self.lo[leaf]) & (points <= self.hi[leaf]), axis=1)
            out[inside] = leaf
        return out

    def observe(self, primitive: int, s: np.ndarray, s_next: np.ndarray, state: int) -> int | None:
        self.visited[state] = True
        self._points.append(np.array(s, dtype=np.float64))
        self._primitives.append(int(primitive))
        self._trial_of.append(self.trials)
        self._open += 1
        return None

    def end_trial(self, trial: FinishedTrial) -> None:
        if self._open == 0:
            return
        last = np.arange(self._open) == self._open - 1
        r = self.rewards
        returns = step_returns(last & trial.terminated, last & trial.success, last, r.gamma, r.step_cost, r.goal,
                               r.failure)
        self._returns.extend(returns.tolist())
        self._open = 0
        self.trials += 1

    def _split(self, leaf: int, feature: int, threshold: float) -> None:
        new_lo, new_hi = self.lo[leaf].copy(), self.hi[leaf].copy()
        new_lo[feature] = threshold
        self.hi[leaf, feature] = threshold
        self.lo = np.vstack([self.lo, new_lo])
        self.hi = np.vstack([self.hi, new_hi])
        self.visited = np.append(self.visited, False)
        self.rated_at.append(0)

    def resegment(self, end_of_trial: bool) -> np.ndarray | None:
        if not end_of_trial or self._open or not self._returns:
            return None
        points = np.array(self._points).reshape(-1, self.dim)
        primitives = np.array(self._primitives, dtype=np.int64)
        trial_of = np.array(self._trial_of, dtype=np.int64)
        returns = np.array(self._returns)
        keep = np.ones(len(points), dtype=bool)
        if self.window:
            keep = trial_of >= self.trials - self.window
        leaves = self.classify_many(points)
        if self.target == "td" and self.q_source is not None:
            returns = self._bootstrapped(leaves, trial_of, returns)
        old = self.n_states
        counts = np.bincount(leaves[keep], minlength=old)
        t = np.eye(old, dtype=np.int64)
        changed = False
        dropped = np.zeros(len(points), dtype=bool)
        for leaf in range(old):
            if self.n_states >= self.max_leaves:
                break
            n = int(counts[leaf])
            if n < self.min_steps or n < self.grow * self.rated_at[leaf]:
                continue
            self.rated_at[leaf] = n
            rows = np.flatnonzero((leaves == leaf) & keep)
            if len(np.unique(trial_of[rows])) < 10:
                continue
            steps = RecordedSteps(points[rows], primitives[rows], trial_of[rows], returns[rows])
            if self.criterion == "needed":  # the default grid's rating: "fit", less a cut the action does not need
                found = supported_cuts(steps, self.n_primitives, 2, "fit", min_t=self.min_t)
                found = needed_cuts(steps, found, self.n_primitives, self.keep_t)
            else:
                found = supported_cuts(steps, self.n_primitives, 2, self.criterion, min_t=self.min_t)
            if not found:
                continue
            cut = found[0]
            self._split(leaf, cut.feature, cut.threshold)
            high = points[rows, cut.feature] > cut.threshold
            self.rated_at[leaf] = int((~high).sum())
            self.rated_at[-1] = int(high.sum())
            if not self.inherit:
                dropped[leaves == leaf] = True
                self.rated_at[leaf] = self.rated_at[-1] = 0
            column = np.zeros((t.shape[0], 1), dtype=np.int64)
            column[leaf, 0] = int(self.carry)
            t[leaf, leaf] = int(self.carry)
            t = np.hstack([t, column])
            changed = True
            if self.print:
                print(f"trial {self.trials}: leaf {leaf} ({n} steps) cut feature {cut.feature} at {cut.threshold:.3g}"
                      f" -> {self.n_states} states", flush=True)
        if not changed:
            return None
        if dropped.any():
            kept = ~dropped
            self._points = [p for p, k in zip(self._points, kept) if k]
            self._primitives = primitives[kept].tolist()
            self._trial_of = trial_of[kept].tolist()
            self._returns = returns[kept].tolist()
        return t

    def _bootstrapped(self, leaves: np.ndarray, trial_of: np.ndarray, returns: np.ndarray) -> np.ndarray:
        """Each step's return until its trial first leaves the step's leaf, then the discounted value
        of the leaf it enters under the current values (U-Tree's target, over the leaf's exit):
        G_t - gamma^(e-t) (G_e - V(leaf_e)), or G_t where the trial ends in the leaf."""
        value = self.q_source.q[:, :self.n_primitives].max(axis=1)
        n = len(leaves)
        exit_at = np.full(n, -1, dtype=np.int64)
        for t in range(n - 2, -1, -1):
            if trial_of[t + 1] != trial_of[t]:
                continue
            exit_at[t] = t + 1 if leaves[t + 1] != leaves[t] else exit_at[t + 1]
        out = returns.copy()
        has = exit_at >= 0
        e = exit_at[has]
        lag = e - np.flatnonzero(has)
        out[has] = returns[has] - self.rewards.gamma ** lag * (returns[e] - value[leaves[e]])
        return out

    def state_arrays(self) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        return {"tree_lo": self.lo.copy(), "tree_hi": self.hi.copy(), "tree_visited": self.visited.copy()}, {
            "n_states": self.n_states, "trials": self.trials}

    def restore(self, arrays: dict[str, np.ndarray], document: dict[str, Any]) -> None:
        raise TypeError("the return tree probe does not restore")

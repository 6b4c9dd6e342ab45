"""States from the returns: one cell while the first trials are recorded, then the product grid
of the axis cuts their returns support (beyond the paper; docs/research-log.md, F16-F20).

The paper grows its states from the local models' prediction errors (policy A) and the reward
outcomes (policy B). On `paper` starts neither finds the cuts a shot needs: the learner pushes
forward from one to three states. This state space instead records every control step of the first
`after` trials, in one cell, with its return to the end of its trial under the learner's own
rewards per control step (`issrl.learner.rewards.TimeRewards`;
`issrl.segmentation.cut_support.step_returns`). After trial `after` it becomes the product grid of
the axis cuts those returns support by the "fit" rating (the value differs; `supported_cuts`, at
most `GRID_CELLS` cells and `GRID_CUTS_PER_FEATURE` cuts a feature, each at `GRID_MIN_T`
standard errors), less the cuts the action does not need, and the record is dropped.

A cut the action does not need is one across which the returns only shift, the primitives
comparing alike and taken in the same shares on both sides (`needed_cuts`): it is dropped, weakest
first, unless its leave-one-out rating (the refined cells' primitive means against each half's
level plus the coarser cell's primitive deviations) reaches `GRID_KEEP_T` standard errors. On
`paper` starts those are the cuts on the goal's size, which "fit" takes because the return falls
with the distance to the goal while the shot does not change; each halves every cell's data.

Each feature that says where a lost object is (`TaskFacts.lost_position_features`) and that the
returns left uncut is then cut at 0: the paper assigns a lost object "large absolute constants
(opposite signs)" by the direction it was lost in (section 5), so the sign of such a feature says
on which side of the robot its object is, or was last seen. Under the first trials' behaviour the
two sides return the same (the learner pushes forward whichever side the goal is on), so no
rating of those returns finds the cut.

The count matrix the grid hands the learner is all zeros: the new states inherit nothing of the
one cell, so eq. 3 gives every (state, primitive) `initial_q` and the values start afresh, each
state trying every primitive by optimism (carried over by eq. 3-4 the same grids did worse).
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations
import os
from typing import Any, ClassVar

import numpy as np

from issrl.learner.checks import check_count
from issrl.learner.rewards import Rewards, TimeRewards
from issrl.learner.states import BuildContext, Cells, FinishedTrial
from issrl.segmentation.cut_support import RecordedSteps, grid_cells, needed_cuts, returns_to_go, step_returns, supported_cuts

__all__ = ["GRID_CELLS", "GRID_CUTS_PER_FEATURE", "GRID_KEEP_T", "GRID_MIN_T", "ReturnGrid", "ReturnGridConfig"]

import os
ENVGRID = bool(os.environ.get("ISS_ENVGRID"))
"""PROBE: the record's returns are the environment's rewards to go (a time limit: endless acting at the last reward)."""

GRID_CELLS = 20
"""Cells the grid may have."""

GRID_MIN_T = 2.0
"""Standard errors over the folds a cut's fit improvement must reach to enter the grid
(docs/research-log.md, "States from the returns")."""

GRID_CUTS_PER_FEATURE = 2
"""Cuts one feature may take (docs/research-log.md, "States from the returns": without the bound
`easy` starts gave grids of up to nine cuts on the goal's size)."""

GRID_KEEP_T = 1.0
"""Standard errors a cut's leave-one-out rating (`needed_cuts`) must reach to stay in the grid,
chosen offline on the first 300 trials' records of `paper` seeds 0-9 and tested on fresh seeds
(docs/research-log.md, "Which of the grid's cuts the action needs")."""


@dataclass(frozen=True)
class ReturnGridConfig:
    """States from the returns (module docstring): one cell for `after` trials, then the grid."""

    strategy: ClassVar[str] = "return-grid"
    local_models: ClassVar[bool] = False
    saved: ClassVar[bool] = True

    after: int = 300
    """Trials recorded in one cell before the grid is built."""

    def __post_init__(self) -> None:
        check_count("after", self.after)

    def check_with(self, rewards: Rewards) -> None:
        """The record's returns are per control step: the rewards must be `TimeRewards`."""
        if not isinstance(rewards, TimeRewards) and not (ENVGRID and rewards.scheme == "env"):
            raise ValueError(f"states.strategy='return-grid' rates cuts by returns per control step: it needs "
                             f"values.rewards.scheme='time', not {rewards.scheme!r}")

    def to_dict(self) -> dict[str, Any]:
        return {"strategy": self.strategy, "after": self.after}

    def build(self, context: BuildContext) -> ReturnGrid:
        rewards = context.rewards
        return ReturnGrid(context.dim, context.n_primitives, self.after, rewards,
                          sides=context.facts.lost_position_features)


class ReturnGrid(Cells):
    """One cell while recording the first `after` trials, then the grid their returns support.

    Args:
        dim: sensor outputs.
        n_primitives: primitives (the record's actions).
        after: trials recorded before the grid is built.
        rewards: the learner's rewards per control step, whose returns rate the cuts.
        sides: features cut at 0 if the returns leave them uncut (module docstring).
        max_cells: cells the grid may have.
    """

    def __init__(self, dim: int, n_primitives: int, after: int, rewards: TimeRewards, sides: tuple[int, ...] = (),
                 max_cells: int = GRID_CELLS) -> None:
        if any(not 0 <= k < dim for k in sides):
            raise ValueError(f"sides={sides!r} must be features of the {dim}")
        self.dim, self.n_primitives, self.after, self.max_cells = dim, n_primitives, after, max_cells
        self.sides, self.rewards = tuple(sides), rewards
        self.cuts: list[list[float]] = [[] for _ in range(dim)]
        # PROBE (advantage directions): rows are extra candidate features z = d . s, set at the build.
        self.directions = np.zeros((0, dim))
        self.offsets = np.zeros(0)
        self.visited = np.zeros(self.n_states, dtype=bool)
        self.trials = 0
        """Trials recorded so far (`after` once the grid is built)."""
        self._points: list[np.ndarray] = []
        self._primitives: list[int] = []
        self._trial_of: list[int] = []
        self._returns: list[float] = []
        self._open = 0
        """Steps of the trial in progress (the record's last ones, their returns not yet known)."""
        self._built = False
        self._env_rewards: list[float] = []

    # ------------------------------------------------------------------ the StateSpace protocol
    @property
    def n_states(self) -> int:
        return int(np.prod([len(c) + 1 for c in self.cuts]))

    @property
    def built(self) -> bool:
        """Whether the grid has replaced the one cell."""
        return self._built

    def _augment(self, points: np.ndarray) -> np.ndarray:
        if not len(self.directions):
            return points
        return np.column_stack([points, points @ self.directions.T + self.offsets])

    def classify(self, s: np.ndarray) -> int:
        return int(grid_cells(self._augment(np.asarray(s, dtype=np.float64)[None, :]), self.cuts)[0])

    def classify_many(self, points: np.ndarray) -> np.ndarray:
        return grid_cells(self._augment(np.asarray(points, dtype=np.float64).reshape(-1, self.dim)), self.cuts)

    def _advantage_directions(self, points: np.ndarray, primitives: np.ndarray, returns: np.ndarray,
                              baseline: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """PROBE: per primitive a least-squares fit of the return on the features; for each pair of
        fitted primitives the difference of their slopes, the direction along which their preference
        changes (ISS_ADV=pairs; ISS_ADV=mean: each primitive against the mean of the others)."""
        mode = os.environ.get("ISS_ADV", "")
        scale = points.std(axis=0)
        scale[scale == 0] = 1.0
        x = np.column_stack([points / scale, np.ones(len(points))])
        need = int(os.environ.get("ISS_ADV_MIN", "50"))
        slopes = {}
        fitted = [a for a in range(self.n_primitives) if (primitives == a).sum() >= max(need, 2 * x.shape[1])]
        if baseline is None:
            for a in fitted:
                rows = primitives == a
                coef, *_ = np.linalg.lstsq(x[rows], returns[rows], rcond=None)
                slopes[a] = coef
        elif len(fitted) >= 2:
            # PROBE (ISS_ADV_BASE): one level per baseline cell shared by every primitive, each
            # primitive's own slopes and intercept beside it (their differences are estimable).
            keep = np.isin(primitives, fitted)
            cells = np.unique(baseline[keep], return_inverse=True)[1]
            blocks = [np.eye(cells.max() + 1)[cells]]
            for a in fitted:
                blocks.append(x[keep] * (primitives[keep] == a)[:, None])
            coef, *_ = np.linalg.lstsq(np.column_stack(blocks), returns[keep], rcond=None)
            start = cells.max() + 1
            for i, a in enumerate(fitted):
                slopes[a] = coef[start + i * x.shape[1]: start + (i + 1) * x.shape[1]]
        if len(slopes) < 2:
            return np.zeros((0, self.dim)), np.zeros(0)
        if mode == "mean" and len(slopes) > 2:
            diffs = [w - np.mean([v for b, v in slopes.items() if b != a], axis=0) for a, w in slopes.items()]
        else:
            diffs = [slopes[a] - slopes[b] for a, b in combinations(sorted(slopes), 2)]
        rows, offsets = [], []
        for d in diffs:
            norm = np.linalg.norm(d[:-1])
            if norm > 0:
                rows.append(d[:-1] / norm / scale)   # back to raw units, z in the features' spread
                offsets.append(d[-1] / norm)         # z = 0 where the fitted returns tie
        out = np.array(rows).reshape(-1, self.dim)
        if os.environ.get("ISS_ADV_PRINT"):
            print("directions (standardised)", np.round(out * scale, 2).tolist(), np.round(offsets, 2).tolist(), flush=True)
        return out, np.array(offsets)

    def observe(self, primitive: int, s: np.ndarray, s_next: np.ndarray, state: int) -> int | None:
        self.visited[state] = True
        if not self._built:
            self._points.append(np.array(s, dtype=np.float64))
            self._primitives.append(int(primitive))
            self._trial_of.append(self.trials)
            self._open += 1
        return None

    # ------------------------------------------------------------------ recording and building
    def reward_seen(self, reward: float) -> None:
        """PROBE (ISS_ENVGRID): the environment's reward of the step just observed."""
        if ENVGRID and not self._built:
            self._env_rewards.append(reward)

    def end_trial(self, trial: FinishedTrial) -> None:
        """The trial in progress ended (a termination, with the goal or not, or a time limit): its
        steps' returns to the end of the trial (`step_returns`)."""
        if self._built or self._open == 0:
            return
        last = np.arange(self._open) == self._open - 1
        r = self.rewards
        if ENVGRID:
            earned = np.array(self._env_rewards[-self._open:])
            self._env_rewards = []
            tail = np.where(last & ~np.asarray(trial.terminated), earned[-1] / (1.0 - r.gamma), 0.0)
            returns = returns_to_go(earned, last, r.gamma, tail)
        else:
            returns = step_returns(last & trial.terminated, last & trial.success, last, r.gamma, r.step_cost, r.goal,
                                   r.failure)
        self._returns.extend(returns.tolist())
        self._open = 0
        self.trials += 1

    def resegment(self, end_of_trial: bool) -> np.ndarray | None:
        """After the `after`-th recorded trial: the grid (the supported cuts the action needs, and
        0 on each of `sides` they leave uncut), and an all-zero count matrix (the values start
        afresh); else None."""
        if self._built or not end_of_trial or self.trials < self.after or self._open:
            return None
        raw = np.array(self._points).reshape(-1, self.dim)
        primitives, returns = np.array(self._primitives, dtype=np.int64), np.array(self._returns)
        if os.environ.get("ISS_ADV"):
            baseline = None
            if os.environ.get("ISS_ADV_BASE"):   # PROBE: the axis grid's cells as the shared baseline
                axis = RecordedSteps(raw, primitives, np.array(self._trial_of, dtype=np.int64), returns)
                axis_found = supported_cuts(axis, self.n_primitives, self.max_cells, "fit", min_t=GRID_MIN_T,
                                            max_per_feature=GRID_CUTS_PER_FEATURE)
                axis_found = needed_cuts(axis, axis_found, self.n_primitives, GRID_KEEP_T)
                baseline = grid_cells(raw, [sorted(c.threshold for c in axis_found if c.feature == k)
                                            for k in range(self.dim)])
            self.directions, self.offsets = self._advantage_directions(raw, primitives, returns, baseline)
        n_features = self.dim + len(self.directions)
        steps = RecordedSteps(self._augment(raw), primitives, np.array(self._trial_of, dtype=np.int64), returns)
        found = supported_cuts(steps, self.n_primitives, self.max_cells, "fit", min_t=GRID_MIN_T,
                               max_per_feature=GRID_CUTS_PER_FEATURE)
        found = needed_cuts(steps, found, self.n_primitives, GRID_KEEP_T)
        old = self.n_states
        cuts = [sorted(c.threshold for c in found if c.feature == k) for k in range(n_features)]
        if os.environ.get("ISS_ADV_PRINT"):
            print("cuts", [(k, np.round(c, 3).tolist()) for k, c in enumerate(cuts) if c], flush=True)
        self.cuts = [c or [0.0] if k in self.sides else c for k, c in enumerate(cuts)]
        zero = os.environ.get("ISS_ADV_ZERO", "")
        for k in range(self.dim, n_features):   # PROBE: the tie of the fitted returns as a cut
            if zero == "add" or (zero == "rated" and self.cuts[k]):
                self.cuts[k] = sorted(set(self.cuts[k]) | {0.0})
            elif zero == "only":
                self.cuts[k] = [0.0]
        self.visited = np.zeros(self.n_states, dtype=bool)
        self.visited[np.unique(grid_cells(steps.points, self.cuts))] = True
        self._points, self._primitives, self._trial_of, self._returns = [], [], [], []
        self._built = True
        return np.zeros((old, self.n_states))

    # ------------------------------------------------------------------ persistence
    def state_arrays(self) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """The record (empty once built) and the visited cells; the cuts and counters."""
        arrays = {
            "grid_points": np.array(self._points, dtype=np.float64).reshape(-1, self.dim),
            "grid_primitives": np.array(self._primitives, dtype=np.int64),
            "grid_trial_of": np.array(self._trial_of, dtype=np.int64),
            "grid_returns": np.array(self._returns, dtype=np.float64),
            "grid_visited": self.visited.copy(),
        }
        document = {"n_states": self.n_states, "cuts": [list(c) for c in self.cuts], "trials": self.trials,
                    "open": self._open, "built": self._built}
        return arrays, document

    def restore(self, arrays: dict[str, np.ndarray], document: dict[str, Any]) -> None:
        """Take up what `state_arrays` saved; arrays that do not fit raise."""
        cuts = [sorted(float(x) for x in c) for c in document["cuts"]]
        if len(cuts) != self.dim:
            raise ValueError(f"saved grid has cuts on {len(cuts)} features, expected {self.dim}")
        self.cuts, self.trials, self._open, self._built = cuts, int(document["trials"]), int(document["open"]), bool(document["built"])
        points = arrays["grid_points"]
        n = len(points)
        if points.shape != (n, self.dim) or not (len(arrays["grid_primitives"]) == len(arrays["grid_trial_of"]) == n):
            raise ValueError(f"saved grid record has inconsistent shapes {points.shape}, {arrays['grid_primitives'].shape}")
        if len(arrays["grid_returns"]) != n - self._open or arrays["grid_visited"].shape != (self.n_states,):
            raise ValueError("saved grid record does not fit its returns or its cells")
        self._points = [row.copy() for row in points]
        self._primitives = arrays["grid_primitives"].astype(np.int64).tolist()
        self._trial_of = arrays["grid_trial_of"].astype(np.int64).tolist()
        self._returns = arrays["grid_returns"].astype(np.float64).tolist()
        self.visited = arrays["grid_visited"].astype(bool).copy()

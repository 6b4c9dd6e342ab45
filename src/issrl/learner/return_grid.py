"""States from the returns: a product grid of axis cuts built once from the first trials' returns
(beyond the paper; docs/research-log.md, "States from the returns").

The paper grows its states from the local models' prediction errors (policy A) and the reward
outcomes (policy B). On `paper` starts neither finds the cuts a shot needs: the learner pushes
forward from one to three states. This state space instead records every control step of the first
`after` trials, in one cell, with its return to the end of its trial under the learner's own
rewards per control step (`issrl.segmentation.cut_support.step_returns`). After trial `after` it
becomes the product grid of the axis cuts those returns support by the "fit" rating (the value
differs; `supported_cuts`, at most `max_cells` cells, `GRID_CELLS` for the learner, and
`GRID_CUTS_PER_FEATURE` cuts a feature, each at `GRID_MIN_T` standard errors), and the record is
dropped. The count matrix it hands the learner is all zeros: the new states inherit nothing of the
one cell, so eq. 3 gives every (state, primitive) `initial_q` and the values start
afresh, each state trying every primitive by optimism (with them carried over by eq. 3-4 the same
grids ended at 6 % where restarted they reached 17 %, docs/research-log.md "Cuts that a run's returns support").

With `action_cuts`, the grid then keeps only the cuts the action needs (`needed_cuts`): a cut
across which the returns only shift, the primitives comparing alike and taken in the same shares,
is dropped, weakest first, unless its leave-one-out rating (the refined cells' primitive means
against each half's level plus the coarser cell's primitive deviations) reaches `GRID_KEEP_T`
standard errors. On `paper` starts those are the cuts on the goal's size, which "fit" takes
because the return falls with the distance to the goal while the shot does not change; each
halves every cell's data (docs/research-log.md, "Which of the grid's cuts the action
needs").

With `sides`, each listed feature that the returns left uncut is cut at 0 as well. These are the
positions of objects the camera can lose: the paper assigns a lost object "large absolute
constants (opposite signs)" by the direction it was lost in (section 5; `ISSConfig.lost_position_features`),
so the sign of such a feature says on which side of the robot its object is, or was last seen.
Under the first trials' behaviour the two sides return the same (the learner pushes forward
whichever side the goal is on), so no rating of those returns finds the cut (docs/research-log.md, "What the
grid from the returns lacks: the goal's side").

With `sides_first` as well, those side cuts need no record: the states are their cells from the
first trial (four on the soccer task: the ball's side by the goal's), and the record is taken over
them. In the real-robot condition's 72 trials on `paper` starts, before any grid, the four cells
score 6.5 % of the last 20 against one cell's 1.5 % (seeds 0-9), from the first trials on: each
cell tries every primitive where one cell pushes forward (docs/research-log.md, "The sides from the
first trial").
"""

from __future__ import annotations

from typing import Any

import numpy as np

from issrl.learner.state_space import LocalModels
from issrl.segmentation.cut_support import RecordedSteps, grid_cells, needed_cuts, step_returns, supported_cuts

__all__ = ["GRID_CELLS", "GRID_CUTS_PER_FEATURE", "GRID_KEEP_T", "GRID_MIN_T", "ReturnGrid"]

GRID_CELLS = 20
"""Cells the learner's grid may have (`ISSConfig.grid_after`): as many as `PositionGrid` has, and
the diagnosis's `--cut-cells` default; the one number measured."""

GRID_MIN_T = 2.0
"""Standard errors over the folds a cut's fit improvement must reach to enter the grid. On `paper`
starts (1,500 trials, the grid after 300, 20 cells; seeds 0-4) the diagnosis's 4 kept one to three
cuts, mostly the ball's size, and the learner ended at 6.0, 30.0, 8.0, 6.0 and 5.5 %; at 2 the
grids took ball x near +-0.45 on four seeds of five too, and it ended at 20.5, 19.0, 24.5, 20.0 and
7.5 % (both before the bound below; docs/research-log.md, "States from the returns")."""

GRID_CUTS_PER_FEATURE = 2
"""Cuts one feature may take, as many as `PositionGrid` has on each. Without the bound, `easy`
starts (seeds 0-4, 1,500 trials) gave 12-20 cells and 94.0, 100, 94.0, 100 and 22.0 % over the
last 200 (seed 4: nine cuts on the goal's size); with it 3-12 cells and 100, 100, 100, 64.5 and
100 %. On `paper` starts (seeds 0-9) it changed one grid of ten (seed 1: 19.0 % to 20.0 %)."""


GRID_KEEP_T = 1.0
"""Standard errors a cut's leave-one-out rating (`needed_cuts`) must reach to stay in the grid
(`action_cuts`). Chosen offline on the first 300 trials' records of `paper` seeds 0-9
(`iss-return-grid`'s grids): the goal-size cuts rated -2.7 to +2.3 (four of seven under 1), every
ball-x cut 1.6 to 6.3 and every ball-size cut 1.0 to 7.1, so 1 drops four goal-size cuts and
nothing else there, where 2 (the level at which cuts enter) also dropped ball cuts and ended at a
mean 26.15 % against `iss-lost-sides`' 28.0 %. Then tested on fresh seeds 10-29: 28.5 % against
20.9 %, higher on 12 of 20, lower on 2 (docs/research-log.md, "Which of the grid's cuts the action
needs")."""


class ReturnGrid:
    """One cell (or the side cells, `sides_first`) while recording the first `after` trials,
    then the grid their returns support.

    Args:
        dim: sensor outputs.
        n_primitives: primitives (the record's actions).
        after: trials recorded before the grid is built.
        max_cells: cells the grid may have.
        gamma, step_cost, goal_reward, failure_reward: the learner's rewards per control step
            (`ISSConfig.step_rewards`): each step's return to the end of its trial.
        sides: features cut at 0 if the returns leave them uncut (module docstring).
        action_cuts: keep only the supported cuts the action needs (module docstring).
        sides_first: cut `sides` at 0 from the first trial (module docstring).
    """

    def __init__(self, dim: int, n_primitives: int, after: int, max_cells: int, *, gamma: float, step_cost: float,
                 goal_reward: float, failure_reward: float, sides: tuple[int, ...] = (),
                 action_cuts: bool = False, sides_first: bool = False) -> None:
        if any(not 0 <= k < dim for k in sides):
            raise ValueError(f"sides={sides!r} must be features of the {dim}")
        if sides_first and not sides:
            raise ValueError("sides_first=True needs sides to cut, not ()")
        self.dim, self.n_primitives, self.after, self.max_cells = dim, n_primitives, after, max_cells
        self.sides, self.action_cuts = tuple(sides), action_cuts
        self.gamma, self.step_cost, self.goal_reward, self.failure_reward = gamma, step_cost, goal_reward, failure_reward
        uncut: list[list[float]] = [[] for _ in range(dim)]
        self.cuts = self._sided(uncut) if sides_first else uncut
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

    # ------------------------------------------------------------------ the StateSpace protocol
    @property
    def n_states(self) -> int:
        return int(np.prod([len(c) + 1 for c in self.cuts]))

    @property
    def size(self) -> int:
        return int(self.visited.sum())

    @property
    def n_data(self) -> int:
        return 0

    @property
    def built(self) -> bool:
        """Whether the grid has replaced the one cell (or the side cells)."""
        return self._built

    def classify(self, s: np.ndarray) -> int:
        return int(grid_cells(np.asarray(s, dtype=np.float64)[None, :], self.cuts)[0])

    def classify_many(self, points: np.ndarray) -> np.ndarray:
        return grid_cells(np.asarray(points, dtype=np.float64).reshape(-1, self.dim), self.cuts)

    def observe(self, primitive: int, s: np.ndarray, s_next: np.ndarray, state: int) -> int | None:
        self.visited[state] = True
        if not self._built:
            self._points.append(np.array(s, dtype=np.float64))
            self._primitives.append(int(primitive))
            self._trial_of.append(self.trials)
            self._open += 1
        return None

    def end_action(self, data: list[int], success: bool) -> None:
        return None

    def record_return(self, data: list[int], value: float) -> None:
        return None

    def local_models(self, state: int) -> LocalModels | None:
        return None

    def representative(self, state: int) -> np.ndarray:
        raise ValueError("a grid of cuts has no representatives: use the primitive action mode")

    # ------------------------------------------------------------------ recording and building
    def end_trial(self, terminated: bool, success: bool) -> None:
        """The trial in progress ended (a termination, with the goal or not, or a time limit): its
        steps' returns to the end of the trial (`step_returns`)."""
        if self._built or self._open == 0:
            return
        last = np.arange(self._open) == self._open - 1
        returns = step_returns(last & terminated, last & success, last, self.gamma, self.step_cost, self.goal_reward,
                               self.failure_reward)
        self._returns.extend(returns.tolist())
        self._open = 0
        self.trials += 1

    def resegment(self, end_of_trial: bool) -> np.ndarray | None:
        """After the `after`-th recorded trial: the grid (the supported cuts, those the action
        needs with `action_cuts`, and 0 on each of `sides` they leave uncut), and an all-zero
        count matrix (the values start afresh); else None."""
        if self._built or not end_of_trial or self.trials < self.after or self._open:
            return None
        steps = RecordedSteps(np.array(self._points).reshape(-1, self.dim), np.array(self._primitives, dtype=np.int64),
                              np.array(self._trial_of, dtype=np.int64), np.array(self._returns))
        found = supported_cuts(steps, self.n_primitives, self.max_cells, "fit", min_t=GRID_MIN_T,
                               max_per_feature=GRID_CUTS_PER_FEATURE)
        if self.action_cuts:
            found = needed_cuts(steps, found, self.n_primitives, GRID_KEEP_T)
        old = self.n_states
        self.cuts = self._sided([sorted(c.threshold for c in found if c.feature == k) for k in range(self.dim)])
        self.visited = np.zeros(self.n_states, dtype=bool)
        self.visited[np.unique(self.classify_many(steps.points))] = True
        self._points, self._primitives, self._trial_of, self._returns = [], [], [], []
        self._built = True
        return np.zeros((old, self.n_states))

    def _sided(self, cuts: list[list[float]]) -> list[list[float]]:
        """`cuts` with 0 on each of `sides` they leave uncut (module docstring)."""
        return [c or [0.0] if k in self.sides else c for k, c in enumerate(cuts)]

    # ------------------------------------------------------------------ persistence
    def arrays(self) -> dict[str, np.ndarray]:
        """The record (empty once built) and the visited cells, for the agent's `.npz`."""
        return {
            "grid_points": np.array(self._points, dtype=np.float64).reshape(-1, self.dim),
            "grid_primitives": np.array(self._primitives, dtype=np.int64),
            "grid_trial_of": np.array(self._trial_of, dtype=np.int64),
            "grid_returns": np.array(self._returns, dtype=np.float64),
            "grid_visited": self.visited.copy(),
        }

    def document(self) -> dict[str, Any]:
        """The cuts and counters, for the agent's JSON."""
        return {"n_states": self.n_states, "cuts": [list(c) for c in self.cuts], "trials": self.trials,
                "open": self._open, "built": self._built}

    def restore(self, arrays: dict[str, np.ndarray], document: dict[str, Any]) -> None:
        """Take up what `arrays` and `document` saved; arrays that do not fit raise."""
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

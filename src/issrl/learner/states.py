"""State spaces of the macro-action Q-learner: what a "state" is (sections 4.1-4.2).

The learner is one loop (`issrl.learner.agent.ISSAgent`) over a state-space strategy. A strategy
is a small frozen configuration whose `build` makes the object the loop runs over, one of the
`StateSpace` protocol:

- `SegmentationConfig` (`issrl.learner.segmented`): the paper's data store (4.1) and its
  segmentation by local models and rewards (4.2), growing as data come in;
- `ReturnGridConfig` (`issrl.learner.return_grid`): one cell while the first trials' returns are
  recorded, then the grid of the axis cuts they support (beyond the paper);
- `FixedGridConfig` (here): any fixed partition (`issrl.baselines.Grid319`, `UniformGrid`), the
  learner's values and actions over a hand-designed state space (the tabular baselines).

A strategy configuration says what it offers the rest of the learner in two class attributes:
`local_models` (whether its states have the local models and representatives that target-state
actions, eq. 2, drive by) and `saved` (whether a model file can rebuild it); and it refuses, in
`check_with`, the rewards it cannot serve.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar, NamedTuple, Protocol

import numpy as np

from issrl.learner.facts import TaskFacts
from issrl.learner.norm import Norm

if TYPE_CHECKING:
    from issrl.learner.rewards import Rewards

__all__ = [
    "BuildContext", "Cells", "FinishedTrial", "FixedGridConfig", "FixedStates", "LocalModels", "Partition", "StateSpace",
]

LocalModels = tuple[np.ndarray, np.ndarray, np.ndarray]
"""(primitives, A stack, b stack) of a state's fitted local models sdot = A s + b, for eq. 2."""


class FinishedTrial(NamedTuple):
    """A trial just ended, as a state space hears of it."""

    data: list[list[int]]
    """The data each of its actions stored, in order."""
    returns: list[float]
    """The discounted return from each action on (`issrl.learner.rewards.action_returns`)."""
    terminated: bool
    """Whether it ended in a terminal state (else at the time limit)."""
    success: bool
    """Whether it reached the goal."""
    step_returns: Sequence[tuple[int, float]] = ()
    """(datum, the discounted return of the environment's rewards from the control step it was
    stored at) for each stored step: the tie split's record."""
    paying: bool = False
    """Whether the task pays while it goes on: a positive reward of the environment's on a step
    that did not terminate its trial, in this trial or an earlier one, under the environment's own
    rewards (`QValues.optimism` is set)."""


@dataclass(frozen=True)
class BuildContext:
    """What a strategy builds its state space from: the task and the learner's other parts."""

    dim: int
    n_primitives: int
    norm: Norm
    """The norm of section 4.1 (`issrl.learner.norm`), whose weights may be read from the first
    trial (then `StateSpace.reweigh` is called)."""
    facts: TaskFacts
    rewards: Rewards
    rng: np.random.Generator
    """The agent's one generator."""
    models_read: bool
    """Whether the actions read the states' local models (target states, eq. 2)."""


class StateSpace(Protocol):
    """What the macro-action loop needs of a state space."""

    @property
    def n_states(self) -> int:
        """Number of states; state ids are `range(n_states)`."""

    @property
    def size(self) -> int:
        """What the training log reports as states (a fixed grid: the states visited)."""

    @property
    def n_data(self) -> int:
        """Data stored (0 where none are)."""

    def classify(self, s: np.ndarray) -> int:
        """The state of a sensor output."""

    def classify_many(self, points: np.ndarray) -> np.ndarray:
        """The states of many sensor outputs (rows), as `classify` gives them."""

    def observe(self, primitive: int, s: np.ndarray, s_next: np.ndarray, state: int) -> int | None:
        """Take in one control step from s (in `state`) to s_next; the datum it went to, if any."""

    def end_action(self, data: list[int], success: bool) -> None:
        """An action that stored `data` ended, reaching the goal or not."""

    def reweigh(self) -> None:
        """The norm's weights were just read from the data (`BuildContext.norm`): re-index what
        is kept in the norm (before `end_trial`)."""

    def end_trial(self, trial: FinishedTrial) -> None:
        """A trial ended (before `resegment(end_of_trial=True)`)."""

    def resegment(self, end_of_trial: bool) -> np.ndarray | None:
        """Re-segment where the data ask for it; the count matrix T (old x new states) if the
        states changed, else None."""

    def lacking(self, state: int) -> np.ndarray | None:
        """(n_primitives,) the visits each primitive still lacks in a state before a cut the state
        space waits for can be tested, which exploration makes up first
        (`issrl.learner.action_generation.ActionGenerator.choose`); None where it waits for none."""

    def local_models(self, state: int) -> LocalModels | None:
        """The fitted local models of a state, for eq. 2 (None: none fitted)."""

    def representative(self, state: int) -> np.ndarray:
        """A state's representative sensor output (eq. 2's target s_d)."""

    def data(self) -> tuple[np.ndarray, np.ndarray]:
        """The stored sensor outputs (rows) and their states; empty where none are stored."""

    def state_arrays(self) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """What a model file keeps of it: arrays, and a JSON-ready document."""

    def restore(self, arrays: dict[str, np.ndarray], document: dict[str, Any]) -> None:
        """Take up what `state_arrays` gave, on a state space built with the same settings."""


class Partition(Protocol):
    """A fixed partition of the observations: `state(observation)` in `range(n_states)`."""

    @property
    def n_states(self) -> int: ...

    def state(self, observation: np.ndarray) -> int: ...


@dataclass(frozen=True)
class FixedGridConfig:
    """The learner's values and actions over a fixed `partition` (the tabular baselines).

    The partition is an object, not plain data, so a learner over it is not saved."""

    strategy: ClassVar[str] = "fixed-grid"
    local_models: ClassVar[bool] = False
    saved: ClassVar[bool] = False

    partition: Partition

    def check_with(self, rewards: Rewards) -> None:
        """Any rewards serve."""

    def to_dict(self) -> dict[str, Any]:
        return {"strategy": self.strategy, "partition": type(self.partition).__name__}

    def build(self, context: BuildContext) -> FixedStates:
        return FixedStates(self.partition)


class Cells:
    """The part of the `StateSpace` protocol shared by state spaces of cells that store no data (a
    fixed partition, the grid from the returns): `size` counts the cells visited so far
    (`visited`), and there are no local models or representatives, so actions are primitives
    (eq. 2 has nothing to go by)."""

    visited: np.ndarray

    @property
    def size(self) -> int:
        return int(self.visited.sum())

    @property
    def n_data(self) -> int:
        return 0

    def end_action(self, data: list[int], success: bool) -> None:
        return None

    def reweigh(self) -> None:
        return None

    def lacking(self, state: int) -> np.ndarray | None:
        return None

    def local_models(self, state: int) -> LocalModels | None:
        return None

    def representative(self, state: int) -> np.ndarray:
        raise ValueError(f"{type(self).__name__} has no representatives: use the primitive action mode")

    def data(self) -> tuple[np.ndarray, np.ndarray]:
        return np.zeros((0, 0)), np.zeros(0, dtype=np.int64)


class FixedStates(Cells):
    """A fixed partition as the learner's state space."""

    def __init__(self, partition: Partition) -> None:
        self.partition = partition
        self.visited = np.zeros(partition.n_states, dtype=bool)

    @property
    def n_states(self) -> int:
        return self.partition.n_states

    def classify(self, s: np.ndarray) -> int:
        return self.partition.state(s)

    def classify_many(self, points: np.ndarray) -> np.ndarray:
        return np.array([self.partition.state(s) for s in points], dtype=np.int64)

    def observe(self, primitive: int, s: np.ndarray, s_next: np.ndarray, state: int) -> int | None:
        self.visited[state] = True
        self.visited[self.partition.state(s_next)] = True
        return None

    def end_trial(self, trial: FinishedTrial) -> None:
        return None

    def resegment(self, end_of_trial: bool) -> np.ndarray | None:
        return None

    def state_arrays(self) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        raise TypeError(f"a learner over a fixed {type(self.partition).__name__} is not saved: its partition is an object")

    def restore(self, arrays: dict[str, np.ndarray], document: dict[str, Any]) -> None:
        raise TypeError(f"a learner over a fixed {type(self.partition).__name__} is not saved: its partition is an object")

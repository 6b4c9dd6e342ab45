"""State spaces of the macro-action Q-learner: what a "state" is (sections 4.1-4.2).

One small protocol, `StateSpace`, and three kinds of it:

- `SegmentedStates`, the paper's: the data store (4.1) and its segmentation into regions by
  local models and rewards (4.2), which grows as data come in and tells the learner, with the
  count matrix T of section 4.4, when its states changed;
- `FixedStates`, any fixed partition (`issrl.baselines.Grid319`, `UniformGrid`): the learner
  over a hand-designed state space, for swap experiments and the tabular baselines;
- `FrozenStates`, a learned segmentation that no longer changes (Q-learning on a frozen
  partition, a diagnosis the paper's incremental method invites).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from issrl.learner.gradients import GradientWindow
from issrl.segmentation.datastore import DataStore
from issrl.segmentation.segmentation import Segmentation
from issrl.segmentation.transfer import count_matrix

__all__ = ["FixedStates", "FrozenStates", "LocalModels", "LostObjects", "Partition", "SegmentedStates", "StateSpace"]

LocalModels = tuple[np.ndarray, np.ndarray, np.ndarray]
"""(primitives, A stack, b stack) of a state's fitted local models sdot = A s + b, for eq. 2."""


@dataclass(frozen=True)
class LostObjects:
    """Which objects an observation has lost: the listed features read +-L (|value| >= threshold)."""

    features: tuple[int, ...] = ()
    threshold: float = 1.5

    def __call__(self, s: np.ndarray) -> tuple[bool, ...]:
        return tuple(abs(float(s[k])) >= self.threshold for k in self.features)

    def changed(self, s: np.ndarray, s_next: np.ndarray) -> bool:
        """Whether an object was lost or found between two observations (`self(s) != self(s_next)`,
        on Python floats: this runs at every control step)."""
        before, after, threshold = s.tolist(), s_next.tolist(), self.threshold
        for k in self.features:
            if (abs(before[k]) >= threshold) != (abs(after[k]) >= threshold):
                return True
        return False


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

    def record_return(self, data: list[int], value: float) -> None:
        """The discounted return from an action that stored `data` to the end of its trial."""

    def resegment(self, end_of_trial: bool) -> np.ndarray | None:
        """Re-segment where the data ask for it; the count matrix T (old x new states) if the
        states changed, else None."""

    def local_models(self, state: int) -> LocalModels | None:
        """The fitted local models of a state, for eq. 2 (None: none fitted)."""

    def representative(self, state: int) -> np.ndarray:
        """A state's representative sensor output (eq. 2's target s_d)."""


class Partition(Protocol):
    """A fixed partition of the observations: `state(observation)` in `range(n_states)`."""

    @property
    def n_states(self) -> int: ...

    def state(self, observation: np.ndarray) -> int: ...


class SegmentedStates:
    """The paper's state space: data (4.1) segmented by local models and rewards (4.2).

    A control step across a visibility change (an object appears or is lost: the +-L jump) is no
    gradient and is not stored (docs/design.md); it also breaks a gradient window's run. The
    gradient of a datum is `gradients`' (`issrl.learner.gradients.GradientWindow`).
    """

    def __init__(self, store: DataStore, segmentation: Segmentation, lost: LostObjects, gradients: GradientWindow) -> None:
        self.store = store
        self.segmentation = segmentation
        self.lost = lost
        self.gradients = gradients
        self.splits = {"A": 0, "B": 0, "V": 0, "M": 0}
        """Splits made so far by policy A (prediction), B (reward), the value split and the motion
        split, for diagnosis (not saved)."""

    @property
    def n_states(self) -> int:
        return self.segmentation.n_states

    @property
    def size(self) -> int:
        return self.segmentation.n_states

    @property
    def n_data(self) -> int:
        return self.store.n

    def classify(self, s: np.ndarray) -> int:
        return self.segmentation.classify(s)

    def classify_many(self, points: np.ndarray) -> np.ndarray:
        return self.segmentation.classify_many(points)

    def observe(self, primitive: int, s: np.ndarray, s_next: np.ndarray, state: int) -> int | None:
        if self.lost.changed(s, s_next):
            self.gradients.reset()
            return None
        found = self.gradients.push(primitive, s, s_next)
        if found is None:
            return None
        position, sdot = found
        # A windowed datum sits at its window's mean, whose state is the segmentation's to find.
        index, _ = self.segmentation.add(primitive, position, sdot, state if self.gradients.window == 1 else None)
        return index

    def end_action(self, data: list[int], success: bool) -> None:
        if data:
            self.store.record_outcome(np.array(data), success)

    def record_return(self, data: list[int], value: float) -> None:
        if data:
            self.store.record_return(np.array(data), value)

    def resegment(self, end_of_trial: bool) -> np.ndarray | None:
        """Policy B, the value split and the motion split (at the end of a trial, when outcomes are
        known), then policy A (4.2)."""
        segmentation = self.segmentation
        old_labels = segmentation.labels[: self.store.n].copy()
        n_old = segmentation.n_states
        splits = []
        if end_of_trial:
            splits = segmentation.reward_resegment()
            valued = segmentation.value_resegment()
            splits += valued + segmentation.motion_resegment(skip={split.parent for split in valued})
        splits += segmentation.resegment()
        if not splits:
            return None
        for split in splits:
            self.splits[split.policy] += 1
        return count_matrix(old_labels, segmentation.labels[: self.store.n], n_old, segmentation.n_states)

    def rescale(self, eps: float, variance_threshold: float, prediction_threshold: float) -> None:
        """Use data-scaled thresholds from now on (`issrl.learner.scales`)."""
        self.store.eps = eps
        self.segmentation.rescale(variance_threshold, prediction_threshold)

    def local_models(self, state: int) -> LocalModels | None:
        found = [(m, model) for m in range(self.store.n_primitives) if (model := self.segmentation.model(state, m)) is not None]
        if not found:
            return None
        return (
            np.array([m for m, _ in found]),
            np.stack([model.coef for _, model in found]),
            np.stack([model.intercept for _, model in found]),
        )

    def representative(self, state: int) -> np.ndarray:
        return self.segmentation.representative(state)


class FrozenStates(SegmentedStates):
    """A learned segmentation used as it is: nothing is stored and nothing splits any more."""

    def __init__(self, states: SegmentedStates) -> None:
        super().__init__(states.store, states.segmentation, states.lost, states.gradients)

    def observe(self, primitive: int, s: np.ndarray, s_next: np.ndarray, state: int) -> int | None:
        return None

    def end_action(self, data: list[int], success: bool) -> None:
        return None

    def record_return(self, data: list[int], value: float) -> None:
        return None

    def resegment(self, end_of_trial: bool) -> np.ndarray | None:
        return None


class FixedStates:
    """A fixed partition (`Grid319`, `UniformGrid`, any `Partition`) as the learner's state space.

    It has no local models (eq. 2 has nothing to go by, so it runs in the "primitive" action
    mode) and `size` counts the states visited so far.
    """

    def __init__(self, partition: Partition) -> None:
        self.partition = partition
        self.visited = np.zeros(partition.n_states, dtype=bool)

    @property
    def n_states(self) -> int:
        return self.partition.n_states

    @property
    def size(self) -> int:
        return int(self.visited.sum())

    @property
    def n_data(self) -> int:
        return 0

    def classify(self, s: np.ndarray) -> int:
        return self.partition.state(s)

    def classify_many(self, points: np.ndarray) -> np.ndarray:
        return np.array([self.partition.state(s) for s in points], dtype=np.int64)

    def observe(self, primitive: int, s: np.ndarray, s_next: np.ndarray, state: int) -> int | None:
        self.visited[state] = True
        self.visited[self.partition.state(s_next)] = True
        return None

    def end_action(self, data: list[int], success: bool) -> None:
        return None

    def record_return(self, data: list[int], value: float) -> None:
        return None

    def resegment(self, end_of_trial: bool) -> np.ndarray | None:
        return None

    def local_models(self, state: int) -> LocalModels | None:
        return None

    def representative(self, state: int) -> np.ndarray:
        raise ValueError("a fixed partition has no representatives: use the primitive action mode")

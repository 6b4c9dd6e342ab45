"""Remembered macro transitions for replay (docs/design.md: beyond the paper).

A macro transition is one finished action of section 4.1: the sensor output where it started, what
it was (a primitive, or the representative of the target state it drove to), the reward it earned,
the sensor output where it ended, whether the trial terminated there, and how many control steps
it lasted. It is kept as sensor
outputs, not state numbers, so that it stays meaningful after any re-segmentation: a replay
classifies it again with the current states.

The memory is a ring buffer of plain arrays, saved with the agent (no pickle).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

if TYPE_CHECKING:
    from issrl.learner.state_space import StateSpace
    from issrl.learner.values import QValues

__all__ = ["NO_PRIMITIVE", "MacroMemory", "MacroTransition", "replay"]

NO_PRIMITIVE = -1
"""The `primitive` of a target-state action."""

_FIELDS = ("start", "primitive", "target", "reward", "end", "terminal", "steps")


class MacroTransition(NamedTuple):
    """One finished action (4.1), in sensor outputs so that it outlives re-segmentation."""

    start: np.ndarray
    primitive: int | None
    """The primitive repeated, or None for a target-state action."""
    target: np.ndarray | None
    """The target state's representative (None for a primitive)."""
    reward: float
    end: np.ndarray
    terminal: bool
    steps: int
    """Control steps it lasted."""


class MacroMemory:
    """The last `capacity` macro transitions, oldest overwritten first.

    >>> memory = MacroMemory(capacity=2, dim=1)
    >>> for k in range(3):
    ...     memory.append(np.array([k]), k, None, -0.1, np.array([k + 1]), False, 1)
    >>> len(memory), sorted(memory.primitive[: len(memory)].tolist())
    (2, [1, 2])
    """

    def __init__(self, capacity: int, dim: int) -> None:
        if capacity < 1:
            raise ValueError(f"capacity={capacity!r} must be a positive integer")
        self.capacity = capacity
        self.dim = dim
        self.start = np.zeros((capacity, dim))
        self.primitive = np.full(capacity, NO_PRIMITIVE, dtype=np.int64)
        self.target = np.zeros((capacity, dim))
        self.reward = np.zeros(capacity)
        self.end = np.zeros((capacity, dim))
        self.terminal = np.zeros(capacity, dtype=bool)
        self.steps = np.zeros(capacity, dtype=np.int64)
        self.appended = 0

    def __len__(self) -> int:
        return min(self.appended, self.capacity)

    def append(
        self,
        start: np.ndarray,
        primitive: int | None,
        target: np.ndarray | None,
        reward: float,
        end: np.ndarray,
        terminal: bool,
        steps: int,
    ) -> None:
        """Remember one transition: `primitive` for a primitive action, `target` for a target state."""
        if (primitive is None) == (target is None):
            raise ValueError("a macro transition has either a primitive or a target state, not both or neither")
        slot = self.appended % self.capacity
        self.start[slot] = start
        self.primitive[slot] = NO_PRIMITIVE if primitive is None else primitive
        self.target[slot] = 0.0 if target is None else target
        self.reward[slot] = reward
        self.end[slot] = end
        self.terminal[slot] = terminal
        self.steps[slot] = steps
        self.appended += 1

    def remember(self, transition: MacroTransition) -> None:
        """`append` one named transition."""
        self.append(*transition)

    def transitions(self, slots: np.ndarray) -> list[MacroTransition]:
        """The transitions in `slots`, as named tuples."""
        found = []
        for k in slots:
            target_action = self.primitive[k] == NO_PRIMITIVE
            found.append(MacroTransition(
                self.start[k], None if target_action else int(self.primitive[k]), self.target[k] if target_action else None,
                float(self.reward[k]), self.end[k], bool(self.terminal[k]), int(self.steps[k]),
            ))
        return found

    def arrays(self) -> dict[str, np.ndarray]:
        """The memory as named arrays (for `agent.npz`), oldest first."""
        order = self.chronological_slots()
        return {f"replay_{name}": getattr(self, name)[order] for name in _FIELDS}

    def chronological_slots(self) -> np.ndarray:
        """Slots of the remembered transitions, oldest first: draw by position in this order and
        a restored memory (whose slots are laid out afresh) gives the same draws."""
        n = len(self)
        first = self.appended % self.capacity if self.appended > self.capacity else 0
        return (first + np.arange(n)) % self.capacity

    @classmethod
    def from_arrays(cls, arrays: dict[str, np.ndarray], capacity: int, dim: int) -> MacroMemory:
        """Rebuild from `arrays()`; shapes are checked and a mismatch raises naming the array."""
        n = len(arrays["replay_reward"])
        if n > capacity:
            raise ValueError(f"saved replay memory holds {n} transitions, more than its capacity {capacity}")
        vectors = {"start", "target", "end"}
        expected = {name: (n, dim) if name in vectors else (n,) for name in _FIELDS}
        memory = cls(capacity, dim)
        for name, shape in expected.items():
            saved = arrays[f"replay_{name}"]
            if saved.shape != shape:
                raise ValueError(f"saved array 'replay_{name}' has shape {saved.shape}, expected {shape}")
            getattr(memory, name)[:n] = saved
        memory.appended = n
        return memory


Update = Callable[[int, int, float, int, np.ndarray, bool, int], None]
"""Eq. 1 for (state, action, reward, next state, next sensor output, terminal, steps)."""


def replay(transitions: Sequence[MacroTransition], states: StateSpace, values: QValues, update: Update) -> None:
    """Eq. 1 again (`update`) for remembered macro transitions, classified with the current states.

    A target-state action counts as the target its representative now falls in, and is skipped
    where that state is not (or no longer) offered as a target (docs/design.md).
    """
    for t in transitions:
        state = states.classify(t.start)
        if t.primitive is not None:
            action = t.primitive
        else:
            target_state = states.classify(t.target)
            if not values.targets[state, target_state]:
                continue
            action = values.n_primitives + target_state
        update(state, action, t.reward, states.classify(t.end), t.end, t.terminal, t.steps)

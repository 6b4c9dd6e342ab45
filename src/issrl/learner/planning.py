"""Values planned from every recorded control step (beyond the paper; docs/design.md, the learner issue).

The paper updates Q once per finished action (eq. 1), so an action's experience is used once and
is lost to the states that a later split creates. Here every control step is also recorded, as
sensor outputs, in a bounded `TrajectoryMemory`; after each trial the recorded trajectories are
re-cut into macro actions under the *current* partition (`recut`: a macro action is one primitive
repeated while the state stays the same, section 4.3's primitive actions) and the action values
are planned on the empirical semi-Markov model those macro actions make (`plan_values`: value
iteration, each (state, primitive)'s backup the mean over its recorded macro actions). The paper's
closing claim, that correct predictions spare tedious exploration, asks for this use of what was
seen.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from issrl.learner.state_space import StateSpace

__all__ = ["MacroActions", "Rewards", "TrajectoryMemory", "plan_values", "recut"]

_FLAGS = ("first", "terminated", "success", "done")


@dataclass(frozen=True)
class Rewards:
    """The reward of a macro action by how it ended (section 6, with the learner's failure reward)."""

    goal: float
    failure: float
    action: float


@dataclass(frozen=True)
class MacroActions:
    """Macro actions re-cut from recorded control steps: one entry per macro action."""

    state: np.ndarray
    primitive: np.ndarray
    reward: np.ndarray
    steps: np.ndarray
    next_state: np.ndarray
    terminal: np.ndarray

    def __len__(self) -> int:
        return len(self.state)


class TrajectoryMemory:
    """The last `capacity` control steps, oldest overwritten first (a ring buffer of plain arrays).

    Each step keeps s, s', the primitive, and flags: the first step of a trial, whether the step
    terminated the trial, reached the goal, or ended the trial (terminated or truncated). The
    states of s and s' under the partition last used are kept too and recomputed only after the
    partition changed (`invalidate`).

    >>> memory = TrajectoryMemory(capacity=2, dim=1)
    >>> for k in range(3):
    ...     memory.record(np.array([k]), k, np.array([k + 1]), 0, 0, first=k == 0, terminated=False, success=False, done=False)
    >>> len(memory), memory.ordered("primitive").tolist()
    (2, [1, 2])
    """

    def __init__(self, capacity: int, dim: int) -> None:
        if not isinstance(capacity, int) or capacity < 1:
            raise ValueError(f"capacity={capacity!r} must be a positive integer")
        self.capacity = capacity
        self.dim = dim
        self.s = np.zeros((capacity, dim))
        self.s_next = np.zeros((capacity, dim))
        self.primitive = np.zeros(capacity, dtype=np.int64)
        self.state = np.zeros(capacity, dtype=np.int64)
        self.next_state = np.zeros(capacity, dtype=np.int64)
        for flag in _FLAGS:
            setattr(self, flag, np.zeros(capacity, dtype=bool))
        self.recorded = 0
        self.stale = False
        """True once the partition changed after the stored states were computed."""

    def __len__(self) -> int:
        return min(self.recorded, self.capacity)

    def record(
        self, s: np.ndarray, primitive: int, s_next: np.ndarray, state: int, next_state: int, *,
        first: bool, terminated: bool, success: bool, done: bool,
    ) -> None:
        """Keep one control step from s (in `state`) to s' (in `next_state`)."""
        slot = self.recorded % self.capacity
        self.s[slot], self.s_next[slot], self.primitive[slot] = s, s_next, primitive
        self.state[slot], self.next_state[slot] = state, next_state
        self.first[slot], self.terminated[slot], self.success[slot], self.done[slot] = first, terminated, success, done
        self.recorded += 1

    def invalidate(self) -> None:
        """The partition changed: the stored states are recomputed before the next use."""
        self.stale = True

    def _order(self) -> np.ndarray:
        n = len(self)
        oldest = self.recorded % self.capacity if self.recorded > self.capacity else 0
        return (oldest + np.arange(n)) % self.capacity

    def ordered(self, name: str) -> np.ndarray:
        """One stored field, oldest step first."""
        return getattr(self, name)[self._order()]

    def macro_actions(self, states: StateSpace, rewards: Rewards, max_steps: int) -> MacroActions:
        """The recorded steps re-cut into macro actions under `states` (`recut`)."""
        if self.stale:
            n = len(self)
            self.state[:n] = states.classify_many(self.s[:n])
            self.next_state[:n] = states.classify_many(self.s_next[:n])
            self.stale = False
        return recut(
            self.ordered("state"), self.ordered("next_state"), self.ordered("primitive"), self.ordered("first"),
            self.ordered("terminated"), self.ordered("success"), self.ordered("done"), rewards, max_steps,
        )

    def arrays(self) -> dict[str, np.ndarray]:
        """The memory as named arrays (for `agent.npz`), oldest first."""
        names = ("s", "s_next", "primitive", "state", "next_state", *_FLAGS)
        arrays = {f"trajectory_{name}": self.ordered(name) for name in names}
        arrays["trajectory_stale"] = np.array(self.stale)
        return arrays

    @classmethod
    def from_arrays(cls, arrays: dict[str, np.ndarray], capacity: int, dim: int) -> TrajectoryMemory:
        """Rebuild from `arrays()`; a shape that does not fit raises naming the array."""
        n = len(arrays["trajectory_primitive"])
        if n > capacity:
            raise ValueError(f"saved trajectory memory holds {n} steps, more than its capacity {capacity}")
        memory = cls(capacity, dim)
        for name in ("s", "s_next", "primitive", "state", "next_state", *_FLAGS):
            saved = arrays[f"trajectory_{name}"]
            shape = (n, dim) if name in ("s", "s_next") else (n,)
            if saved.shape != shape:
                raise ValueError(f"saved array 'trajectory_{name}' has shape {saved.shape}, expected {shape}")
            getattr(memory, name)[:n] = saved
        memory.recorded = n
        memory.stale = bool(arrays["trajectory_stale"])
        return memory


def recut(
    state: np.ndarray, next_state: np.ndarray, primitive: np.ndarray, first: np.ndarray, terminated: np.ndarray,
    success: np.ndarray, done: np.ndarray, rewards: Rewards, max_steps: int,
) -> MacroActions:
    """Cut consecutive control steps (oldest first) into macro actions of section 4.3.

    A macro action is a run of steps with one primitive from one state; it ends where the state
    changes, the trial ends, the next step starts a trial or takes another primitive, or it has
    lasted `max_steps` (the learner's step cap, 4.1). A run cut by a change of primitive ends in its
    own state (the recorded policy changed its mind, and that is what was seen).

    >>> cut = recut(np.array([0, 0, 1]), np.array([0, 1, 1]), np.array([2, 2, 2]), np.array([1, 0, 0], bool),
    ...             np.array([0, 0, 1], bool), np.array([0, 0, 1], bool), np.array([0, 0, 1], bool),
    ...             Rewards(goal=1.0, failure=-1.0, action=-0.1), max_steps=60)
    >>> cut.state.tolist(), cut.steps.tolist(), cut.next_state.tolist(), cut.reward.tolist()
    ([0, 1], [2, 1], [1, 1], [-0.1, 1.0])
    """
    n = len(state)
    if n == 0:
        empty = np.zeros(0, dtype=np.int64)
        return MacroActions(empty, empty, np.zeros(0), empty, empty, np.zeros(0, dtype=bool))
    ends = done | (next_state != state)
    ends[-1] = True
    ends[:-1] |= first[1:] | (primitive[1:] != primitive[:-1])
    # The step cap: a run of k steps is cut every max_steps steps.
    run = np.concatenate([[0], np.cumsum(ends[:-1])])
    run_start = np.flatnonzero(np.concatenate([[True], ends[:-1]]))
    position = np.arange(n) - run_start[run]
    ends |= (position + 1) % max_steps == 0
    last = np.flatnonzero(ends)
    begin = np.concatenate([[0], last[:-1] + 1])
    reward = np.where(success[last], rewards.goal, np.where(terminated[last], rewards.failure, rewards.action))
    return MacroActions(
        state=state[begin].astype(np.int64), primitive=primitive[begin].astype(np.int64), reward=reward,
        steps=(last - begin + 1).astype(np.int64), next_state=next_state[last].astype(np.int64),
        terminal=terminated[last].copy(),
    )


def plan_values(
    macros: MacroActions, q: np.ndarray, n_primitives: int, discount: np.ndarray, tolerance: float = 1e-6,
    max_sweeps: int = 1000,
) -> tuple[np.ndarray, np.ndarray]:
    """Value iteration on the empirical semi-Markov model of the recorded macro actions.

    Q(x, m) = mean over the macro actions of m from x of [r + d V(x')] (r alone at a termination),
    where d is each one's `discount` (gamma, or gamma to its duration) and V(x) = max over the row of
    Q. Pairs never recorded keep their value in `q` (eq. 1's, or the initial one). Sweeps stop when
    no value moves more than `tolerance`.

    Returns:
        (planned copy of `q`, mask of the (state, primitive) pairs that were planned).
    """
    q = np.array(q, dtype=np.float64)
    n_states = q.shape[0]
    pair = macros.state * n_primitives + macros.primitive
    counts = np.bincount(pair, minlength=n_states * n_primitives).reshape(n_states, n_primitives)
    planned = counts > 0
    if not planned.any():
        return q, planned
    reward_sum = np.bincount(pair, weights=macros.reward, minlength=n_states * n_primitives).reshape(n_states, n_primitives)
    bootstrap = np.where(macros.terminal, 0.0, discount)
    for _ in range(max_sweeps):
        value = q.max(axis=1)
        backup = np.bincount(pair, weights=bootstrap * value[macros.next_state], minlength=n_states * n_primitives)
        new = (reward_sum + backup.reshape(n_states, n_primitives))[planned] / counts[planned]
        change = float(np.max(np.abs(new - q[:, :n_primitives][planned])))
        q[:, :n_primitives][planned] = new
        if change <= tolerance:
            break
    return q, planned

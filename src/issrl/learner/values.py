"""The action values of the learner: eq. 1 and their reuse after re-segmentation (eq. 3, 4).

Q(state, action) over the actions of section 4.3: columns 0..n_primitives-1 are the primitives
repeated until the state changes; with target states (the "paper" action mode), column
n_primitives + j is "go to state j" (eq. 2), offered in a state once j was seen to follow it.

A finished action is kept as a `MacroTransition`, in sensor outputs rather than state numbers, so
that `replay` can apply eq. 1 to it again after any re-segmentation (the backward replay of each
trial, beyond the paper: Lin's backward experience replay; docs/design.md).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from issrl.segmentation.transfer import transfer_q

if TYPE_CHECKING:
    from issrl.learner.rewards import Rewards
    from issrl.learner.states import StateSpace

__all__ = ["KNOWN_AFTER", "MacroTransition", "QValues", "q_learning_update", "replay"]

KNOWN_AFTER = 20
"""Where the values are optimistic (`QValues.optimism`), an action counts as known in a state after
this many updates there (R-max's rule; docs/research-log.md F47, F53; 60 with the tie at 90, F55,
was not better)."""


def q_learning_update(q: float, reward: float, next_value: float, alpha: float, gamma: float, terminal: bool) -> float:
    """Eq. 1: (1 - alpha) Q(s, a) + alpha (r + gamma max_a' Q(s', a')); r alone when s' is terminal.

    >>> round(q_learning_update(0.0, -0.1, 1.0, alpha=0.5, gamma=0.9, terminal=False), 10)
    0.4
    """
    target = reward if terminal else reward + gamma * next_value
    return (1.0 - alpha) * q + alpha * target


class QValues:
    """The Q table, with target-state columns when `with_targets`.

    Attributes:
        q: (n_states, n_primitives [+ n_states]) action values.
        targets: (n_states, n_states) which target states each state offers (all False without
            target columns).
        tried: (the shape of q) which actions have a value from experience, kept when
            `track_tried` (None otherwise): untried actions are tried first
            (`issrl.learner.action_generation.ActionGenerator.choose`) where `initial_q` cannot be
            known to be optimistic, the environment's own rewards (`issrl.learner.rewards.EnvRewards`).
        uses: (the shape of q) how often each action was updated, kept with `tried`: among equally
            valued actions the least used is chosen when exploring.
        optimism: where the values track what was tried, under the environment's own rewards,
            once the environment pays a positive reward on a step that does not end the trial
            (a task that pays while it goes on): the largest such over 1 - gamma, the most an
            endless run of them is worth (None before). From then on an action is known in a
            state after `KNOWN_AFTER` updates there (`known`); one not yet known is tried first
            and is worth `optimism` in the bootstrap. Where every reward is +1 a step (CartPole)
            a value from a future not yet seen is pessimistic, and the action that fails slowly
            would keep its state (docs/research-log.md F47, F53).
    """

    def __init__(self, n_states: int, n_primitives: int, initial_q: float, with_targets: bool,
                 track_tried: bool = False) -> None:
        self.n_primitives = n_primitives
        self.initial_q = initial_q
        self.with_targets = with_targets
        self.q = np.full((n_states, n_primitives + (n_states if with_targets else 0)), initial_q)
        self.targets = np.zeros((n_states, n_states), dtype=bool)
        self.tried: np.ndarray | None = np.zeros(self.q.shape, dtype=bool) if track_tried else None
        self.uses: np.ndarray | None = np.zeros(self.q.shape, dtype=np.int64) if track_tried else None
        self.optimism: float | None = None

    @property
    def n_states(self) -> int:
        return self.q.shape[0]

    def columns(self, state: int, offer_targets: bool) -> np.ndarray:
        """The action columns offered in a state: the primitives, and its targets if asked."""
        columns = np.arange(self.n_primitives)
        if offer_targets and self.with_targets:
            columns = np.concatenate([columns, self.n_primitives + np.flatnonzero(self.targets[state])])
        return columns

    def update(
        self, state: int, action: int, reward: float, next_value: float, alpha: float, gamma: float, terminal: bool
    ) -> None:
        """Eq. 1 for one finished action; where the values track what was tried, an action's first
        update sets its value to the target (it had none to mix with)."""
        if self.tried is not None and not self.tried[state, action]:
            alpha = 1.0
            self.tried[state, action] = True
        if self.uses is not None:
            self.uses[state, action] += 1
        self.q[state, action] = q_learning_update(self.q[state, action], reward, next_value, alpha, gamma, terminal)

    def see_reward(self, reward: float, rewards: Rewards, terminated: bool) -> None:
        """Raise `optimism` to a positive reward of the environment's over 1 - gamma, paid on a
        step that did not terminate the trial (the environment's own rewards, values that track
        what was tried; a goal's one reward, as the point task's, is no run of them)."""
        if (reward > 0 and not terminated and self.uses is not None and rewards.scheme == "env"
                and rewards.gamma < 1.0):
            bound = reward / (1.0 - rewards.gamma)
            if self.optimism is None or bound > self.optimism:
                self.optimism = bound

    def known(self, state: int, columns: np.ndarray) -> np.ndarray | None:
        """Which of `columns` have a value to trust in a state: tried, or, once the values are
        optimistic, updated `KNOWN_AFTER` times there (None: the values do not track it)."""
        if self.tried is None or self.uses is None:
            return None
        if self.optimism is not None:
            return self.uses[state, columns] >= KNOWN_AFTER
        return self.tried[state, columns]

    def best(self, state: int, columns: np.ndarray) -> float:
        """The state's value, the largest of `columns`' values: of those known, where the values
        track what was tried and any is (an untried action has no value to bootstrap from), and at
        least `optimism` while one is not known."""
        q = self.q[state, columns]
        known = self.known(state, columns)
        if known is None:
            return float(q.max())
        if known.any():
            if self.optimism is not None and not known.all():
                return max(float(q[known].max()), self.optimism)
            return float(q[known].max())
        if self.optimism is not None:
            return self.optimism
        return float(q.max())

    def add_target(self, state: int, successor: int, action: int) -> None:
        """Offer `successor` as a target state of `state` (4.3), valued like the action that got there.

        A new target starts from the Q of the action that just reached it rather than from
        `initial_q`: with the paper's negative action reward, 0 would be optimistic and every newly
        seen successor would be tried before anything learned.
        """
        if not self.targets[state, successor]:
            self.targets[state, successor] = True
            self.q[state, self.n_primitives + successor] = self.q[state, action]
            if self.tried is not None:
                self.tried[state, self.n_primitives + successor] = True

    def transfer(self, t: np.ndarray) -> None:
        """Eq. 3-4 after a re-segmentation with count matrix `t` (n_old x n_new): new Q rows, and
        target columns, are the count-weighted mix of the old ones."""
        n_old, n_new = t.shape
        p, default = self.n_primitives, self.initial_q
        rows = transfer_q(self.q[:n_old], t, default)  # eq. 3 over the states
        moved = (t > 0).astype(np.int64)
        if self.tried is not None:  # a new state has tried what one of its old states tried
            tried = self.tried[:n_old].astype(np.int64)
            found = np.zeros((n_new, rows.shape[1] if not self.with_targets else p + n_new), dtype=bool)
            found[:, :p] = (moved.T @ tried[:, :p]) > 0
            if self.with_targets:
                found[:, p:] = (moved.T @ tried[:, p:p + n_old] @ moved) > 0
            self.tried = found
            uses = np.zeros(found.shape, dtype=np.int64)
            import os
            if os.environ.get("ISS_USES_SHARE") == "1":  # PROBE: a new state's uses by its share of the old data
                share = t / np.maximum(t.sum(axis=1, keepdims=True), 1)
                uses[:, :p] = np.floor(share.T @ self.uses[:n_old, :p] + 1e-9).astype(np.int64)
            else:
                uses[:, :p] = moved.T @ self.uses[:n_old, :p]
            if self.with_targets:
                uses[:, p:] = moved.T @ self.uses[:n_old, p:p + n_old] @ moved
            self.uses = uses
        if not self.with_targets:
            self.q = rows
            self.targets = np.zeros((n_new, n_new), dtype=bool)
            return
        q = np.empty((n_new, p + n_new))
        q[:, :p] = rows[:, :p]
        q[:, p:] = transfer_q(rows[:, p:].T, t, default).T  # and over the target states
        # A new state offers a target where one of its old states offered one of the target's.
        targets = (moved.T @ self.targets[:n_old, :n_old].astype(np.int64) @ moved) > 0
        np.fill_diagonal(targets, False)
        self.q, self.targets = q, targets

    def arrays(self) -> dict[str, np.ndarray]:
        """The values as named arrays (what a saved model holds)."""
        found = {"q": self.q, "targets": self.targets}
        if self.tried is not None:
            found["tried"], found["uses"] = self.tried, self.uses
        if self.optimism is not None:
            found["optimism"] = np.array(self.optimism)
        return found

    @classmethod
    def from_arrays(
        cls, arrays: dict[str, np.ndarray], n_primitives: int, initial_q: float, n_states: int, with_targets: bool,
        track_tried: bool = False,
    ) -> QValues:
        """Rebuild saved values (`arrays`) of `n_states` states; arrays that are missing or do not
        fit raise naming the array."""
        width = n_primitives + (n_states if with_targets else 0)
        expected = {"q": (n_states, width), "targets": (n_states, n_states)}
        if track_tried:
            expected["tried"] = expected["uses"] = (n_states, width)
        for name, shape in expected.items():
            if name not in arrays:
                raise ValueError(f"saved array {name!r} is missing")
            if arrays[name].shape != shape:
                raise ValueError(f"saved array {name!r} has shape {arrays[name].shape}, expected {shape}")
        values = cls(0, n_primitives, initial_q, with_targets, track_tried)
        values.q, values.targets = arrays["q"].astype(np.float64), arrays["targets"].astype(bool)
        if track_tried:
            values.tried, values.uses = arrays["tried"].astype(bool), arrays["uses"].astype(np.int64)
        if "optimism" in arrays:
            if arrays["optimism"].shape != ():
                raise ValueError(f"saved array 'optimism' has shape {arrays['optimism'].shape}, expected ()")
            values.optimism = float(arrays["optimism"])
        return values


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


Update = Callable[[int, int, float, int, np.ndarray, bool, int], None]
"""Eq. 1 for (state, action, reward, next state, next sensor output, terminal, steps)."""


def replay(transitions: Sequence[MacroTransition], states: StateSpace, values: QValues, update: Update) -> None:
    """Eq. 1 again (`update`) for finished macro transitions, classified with the current states.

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

"""Action generation (section 4.3): which action to take, and which primitive it executes now.

An action is a sequence of primitives until the state changes (4.1). In the "paper" mode a state
in which every object is in view offers its observed successor states as *targets*: at every
step the primitive whose predicted gradient best points from the current sensor output to the
target's representative is executed (eq. 2), with the current state's local models. Where an
object is lost eq. 2 cannot be applied, and the action is one primitive repeated. In the
"primitive" mode every action is one primitive repeated.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from issrl.learner.state_space import LocalModels, LostObjects, StateSpace
from issrl.learner.values import QValues

__all__ = ["ActionGenerator", "Macro", "eq2_primitive"]


def eq2_primitive(
    target: np.ndarray, s: np.ndarray, primitives: np.ndarray, coef: np.ndarray, intercept: np.ndarray, weights: np.ndarray
) -> int:
    """Eq. 2: the primitive whose predicted gradient is closest to the desired one (4.3).

    m_d = argmin_m |sdot_d - (A_m s + b_m)|_W^2, with sdot_d = s_d - s.

    Args:
        target: s_d, the target state's representative.
        s: the current sensor output s_j.
        primitives: the primitives that have a local model here, shape (k,).
        coef, intercept: their models' A (k, dim, dim) and b (k, dim).
        weights: the norm's per-feature weights.
    """
    desired = np.asarray(target) - s
    gap = (np.matmul(coef, s) + intercept - desired) * weights
    return int(primitives[np.einsum("ij,ij->i", gap, gap).argmin()])


@dataclass
class Macro:
    """The action being executed: a primitive repeated, or a target state driven to by eq. 2."""

    state: int
    """The state it started in."""
    action: int
    """Its Q column."""
    start: np.ndarray
    target: np.ndarray | None = None
    """The target state's representative (None: a primitive repeated)."""
    models: LocalModels | None = None
    """The start state's local models, for eq. 2."""
    steps: int = 0
    data: list[int] = field(default_factory=list)
    """The data its steps were stored in (their outcome is recorded when it ends)."""

    @property
    def primitive(self) -> int | None:
        """The repeated primitive, or None for a target-state action."""
        return self.action if self.target is None else None


class ActionGenerator:
    """Chooses actions epsilon-greedily over the offered ones and turns them into primitives.

    Args:
        mode: "paper" (target states where every object is in view) or "primitive".
        n_primitives: number of primitives.
        epsilon: share of random actions.
        lost: which objects an observation has lost.
        weights: the norm's weights (eq. 2).
        cut_margin: how much better another action must be for a primitive cut by the step cap
            in its own state to stop (`ISSConfig.cut_margin`); None: a fresh choice at every cut.
    """

    def __init__(
        self, mode: str, n_primitives: int, epsilon: float, lost: LostObjects, weights: np.ndarray,
        cut_margin: float | None = None,
    ) -> None:
        self.mode = mode
        self.n_primitives = n_primitives
        self.epsilon = epsilon
        self.lost = lost
        self.weights = weights
        self.cut_margin = cut_margin

    def offers_targets(self, s: np.ndarray) -> bool:
        """Whether target states are offered at s: the paper mode with every object in view."""
        return self.mode == "paper" and not any(self.lost(s))

    def columns(self, values: QValues, state: int, s: np.ndarray) -> np.ndarray:
        """The actions offered in `state` at s."""
        return values.columns(state, self.offers_targets(s))

    def choose(
        self, values: QValues, states: StateSpace, state: int, s: np.ndarray, rng: np.random.Generator, explore: bool,
        cut: Macro | None = None,
    ) -> Macro:
        """Epsilon-greedy over the offered actions (ties broken at random).

        `cut`: the action just ended by the step cap without a change of state (the agent passes
        it only if it moved the sensor output by more than the merge radius). With a
        `cut_margin`, a repeated primitive goes on while its value is within the margin of the
        best offered one, before any random choice."""
        columns = self.columns(values, state, s)
        if self.cut_margin is not None and cut is not None and cut.primitive is not None and cut.state == state:
            q = values.q[state, columns]
            if values.q[state, cut.action] >= q.max() - self.cut_margin:
                return Macro(state, cut.action, s)
        if explore and rng.random() < self.epsilon:
            action = int(columns[rng.integers(len(columns))])
        else:
            q = values.q[state, columns]
            best = columns[q == q.max()]
            action = int(best[rng.integers(len(best))]) if len(best) > 1 else int(best[0])
        if action < self.n_primitives:
            return Macro(state, action, s)
        target = action - self.n_primitives
        return Macro(state, action, s, states.representative(target).copy(), states.local_models(state))

    def primitive(self, macro: Macro, s: np.ndarray, rng: np.random.Generator) -> int:
        """The primitive to execute now: the macro's own, or eq. 2 toward its target state
        (a random one where the start state has no local model yet)."""
        if macro.target is None:
            return macro.action
        if macro.models is None:
            return int(rng.integers(self.n_primitives))
        primitives, coef, intercept = macro.models
        return eq2_primitive(macro.target, s, primitives, coef, intercept, self.weights)

    def learns_target(self, macro: Macro, s: np.ndarray, s_next: np.ndarray, next_state: int, done: bool) -> bool:
        """Whether a finished action makes `next_state` a target of its start state (4.3): it
        changed the state, the trial goes on, and every object was in view at both ends."""
        return (
            self.mode == "paper" and next_state != macro.state and not done
            and not any(self.lost(s)) and not any(self.lost(s_next))
        )

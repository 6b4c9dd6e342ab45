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
from typing import TYPE_CHECKING

import numpy as np

from issrl.learner.facts import LostObjects
from issrl.learner.norm import Norm
from issrl.learner.states import LocalModels, StateSpace
from issrl.learner.values import QValues

if TYPE_CHECKING:
    from issrl.learner.config import ActionsConfig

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
    earned: list[float] = field(default_factory=list)
    """The environment's reward of each of its control steps (in training)."""

    @property
    def primitive(self) -> int | None:
        """The repeated primitive, or None for a target-state action."""
        return self.action if self.target is None else None


class ActionGenerator:
    """Chooses actions epsilon-greedily over the offered ones and turns them into primitives.

    Args:
        config: the action settings (`issrl.learner.config.ActionsConfig`).
        n_primitives: number of primitives.
        lost: which objects an observation has lost.
        norm: the norm of section 4.1 (eq. 2, and how far an action moved).
    """

    def __init__(self, config: ActionsConfig, n_primitives: int, lost: LostObjects, norm: Norm) -> None:
        self.config = config
        self.n_primitives = n_primitives
        self.lost = lost
        self.norm = norm

    def offers_targets(self, s: np.ndarray) -> bool:
        """Whether target states are offered at s: the paper mode with every object in view."""
        return self.config.mode == "paper" and not any(self.lost(s))

    def columns(self, values: QValues, state: int, s: np.ndarray) -> np.ndarray:
        """The actions offered in `state` at s."""
        return values.columns(state, self.offers_targets(s))

    def ended(self, macro: Macro, state: int) -> bool:
        """Whether an action ends: the state changed, or it reached the step cap (4.1)."""
        return state != macro.state or macro.steps >= self.config.max_macro_steps

    def choose(
        self, values: QValues, states: StateSpace, state: int, s: np.ndarray, rng: np.random.Generator, explore: bool,
        previous: Macro | None = None,
    ) -> Macro:
        """Epsilon-greedy over the offered actions (ties broken at random); when exploring and the
        values track what was tried (`QValues.tried`), an offered action never tried in the state
        comes before the greedy choice (once the values are optimistic, one not yet known,
        `QValues.known`), then an offered primitive of which the state space lacks visits
        (`StateSpace.lacking`, the one lacking most; docs/research-log.md F57, F61), and among equally
        valued ones the least used (`QValues.uses`; F42).

        `previous`: the action that just ended. With `ActionsConfig.persist`, a repeated primitive
        cut by the step cap in the state it started in, having moved the sensor output by more
        than `persist.moved` since it began, goes on while its value is within `persist.margin`
        of the best offered one, before any random choice."""
        columns = self.columns(values, state, s)
        if self._persists(values, state, s, columns, previous):
            assert previous is not None
            return Macro(state, previous.action, s)
        known = values.known(state, columns) if explore else None
        untried = columns[~known] if known is not None else columns[:0]
        lacking = states.lacking(state) if explore else None
        short = columns[:0]
        if lacking is not None:
            primitives = columns[columns < self.n_primitives]
            short = primitives[lacking[primitives] > 0]
        if explore and rng.random() < self.config.epsilon:
            action = int(columns[rng.integers(len(columns))])
        elif len(untried):
            action = int(untried[rng.integers(len(untried))]) if len(untried) > 1 else int(untried[0])
        elif len(short):
            most = short[lacking[short] == lacking[short].max()]
            action = int(most[rng.integers(len(most))]) if len(most) > 1 else int(most[0])
        else:
            q = values.q[state, columns]
            best = columns[q == q.max()]
            if explore and values.uses is not None and len(best) > 1:
                used = values.uses[state, best]
                best = best[used == used.min()]
            action = int(best[rng.integers(len(best))]) if len(best) > 1 else int(best[0])
        if action < self.n_primitives:
            return Macro(state, action, s)
        target = action - self.n_primitives
        return Macro(state, action, s, states.representative(target).copy(), states.local_models(state))

    def _persists(self, values: QValues, state: int, s: np.ndarray, columns: np.ndarray, previous: Macro | None) -> bool:
        """Whether `previous` goes on (`choose`)."""
        persist = self.config.persist
        if persist is None or previous is None or previous.primitive is None or previous.state != state:
            return False
        if float(np.linalg.norm((s - previous.start) * self.norm.weights)) <= persist.moved:
            return False
        return bool(values.q[state, previous.action] >= values.q[state, columns].max() - persist.margin)

    def primitive(self, macro: Macro, s: np.ndarray, rng: np.random.Generator) -> int:
        """The primitive to execute now: the macro's own, or eq. 2 toward its target state
        (a random one where the start state has no local model yet)."""
        if macro.target is None:
            return macro.action
        if macro.models is None:
            return int(rng.integers(self.n_primitives))
        primitives, coef, intercept = macro.models
        return eq2_primitive(macro.target, s, primitives, coef, intercept, self.norm.weights)

    def learn_target(self, values: QValues, macro: Macro, s: np.ndarray, s_next: np.ndarray, next_state: int,
                     done: bool) -> None:
        """Offer `next_state` as a target of the finished action's start state (4.3), where the
        action changed the state, the trial goes on, and every object was in view at both ends
        (the paper mode only)."""
        if (
            self.config.mode == "paper" and next_state != macro.state and not done
            and not any(self.lost(s)) and not any(self.lost(s_next))
        ):
            values.add_target(macro.state, next_state, macro.action)

"""What the learner is told of its task: the goal, its sensor outputs' scales and time step, and
which features say that an object is lost (sections 4.1 and 5).

These are facts of a task, not settings of the learner: a named learner means the same on every
task, and meets each with that task's `TaskFacts` (`issrl.presets.task_facts` for the soccer
task's two conditions; `TaskFacts()` for a Gymnasium task that says nothing of itself).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields
from typing import Any

import gymnasium as gym
import numpy as np

from issrl.learner.checks import check_count, check_finite, check_positive
from issrl.trials import check_success_rule, return_rule

__all__ = ["LostObjects", "TaskFacts"]


@dataclass(frozen=True)
class TaskFacts:
    """A task's facts, as the learner reads them.

    Every distance is in the weighted norm |x|_W = sqrt(sum_k (w_k x_k)^2) of section 4.1 and every
    gradient is per `dt_s` seconds, so the learner's thresholds are in these units.
    """

    success_when: str | None = None
    """What counts as reaching the goal (`issrl.trials.is_success`): "terminated" (a terminal
    state, not a time limit: MountainCar, Acrobot), "positive_reward" (a terminating step that
    paid > 0: the soccer task, whose ball out of play terminates too) or "return>=X" (a trial's
    return of at least X, however it ended: a task whose termination is not a goal, CartPole);
    None: the environment's, a return of its registry's reward threshold where it has one, else
    a termination (`success_rule`)."""
    feature_weights: tuple[float, ...] | None = None
    """Weights of the norm, 1 / (typical range of each feature); None: 1 / (high - low) of the
    observation space's bounds, or where a bound is missing, read from the first trial's data
    (`issrl.learner.norm`)."""
    dt_s: float = 1.0
    """Seconds per control step: a gradient is (s' - s) / dt_s."""
    gradient_window: int = 1
    """Control steps of one primitive a datum's gradient is fitted over (`issrl.learner.gradients`):
    1, the one-step difference; more on a noisy sensor (the real-robot condition)."""
    lost_position_features: tuple[int, ...] = ()
    """Features that read +-L when their object is lost, the sign its side (section 5; the soccer
    task: the ball's and the goal's image positions, (0, 2))."""
    lost_position_threshold: float = 1.5
    """A feature listed above with |value| >= this marks its object as lost."""

    def __post_init__(self) -> None:
        if self.success_when is not None:
            check_success_rule(self.success_when)
        check_positive("dt_s", self.dt_s)
        check_count("gradient_window", self.gradient_window)
        check_finite("lost_position_threshold", self.lost_position_threshold)
        if self.feature_weights is not None:
            weights = np.asarray(self.feature_weights, dtype=np.float64)
            if weights.ndim != 1 or not np.all(np.isfinite(weights)) or np.any(weights <= 0):
                raise ValueError(f"feature_weights={self.feature_weights!r} must be positive finite numbers")
            object.__setattr__(self, "feature_weights", tuple(float(w) for w in weights))
        object.__setattr__(self, "lost_position_features", tuple(int(k) for k in self.lost_position_features))

    def check_dim(self, dim: int) -> None:
        """Refuse facts that do not fit an observation of `dim` features."""
        if self.feature_weights is not None and len(self.feature_weights) != dim:
            raise ValueError(f"feature_weights has {len(self.feature_weights)} entries, the observation {dim}")
        for k in self.lost_position_features:
            if not 0 <= k < dim:
                raise ValueError(f"lost_position_features entry {k} is outside the observation's {dim} features")

    def success_rule(self, env: gym.Env) -> str:
        """The rule a trial on `env` is judged by: `success_when`, else the environment's.

        >>> TaskFacts().success_rule(gym.make("CartPole-v1")), TaskFacts("terminated").success_rule(gym.make("CartPole-v1"))
        ('return>=475', 'terminated')
        """
        if self.success_when is not None:
            return self.success_when
        threshold = None if env.spec is None else env.spec.reward_threshold
        return "terminated" if threshold is None else return_rule(threshold)

    @property
    def lost(self) -> LostObjects:
        """Which objects an observation has lost."""
        return LostObjects(self.lost_position_features, self.lost_position_threshold)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, values: dict[str, Any]) -> TaskFacts:
        """Build from a mapping, refusing unknown names with the list of known ones."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise ValueError(f"unknown task fact(s) {unknown}; known: {sorted(known)}")
        values = {k: tuple(v) if isinstance(v, list) else v for k, v in values.items()}
        return cls(**values)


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

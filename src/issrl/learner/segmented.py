"""The paper's state space: data (4.1) segmented by local models and rewards (4.2).

`SegmentationConfig` is the strategy's settings; `SegmentedStates` the state space it builds: every
control step's (primitive, sensor output, gradient) goes into the data store (4.1, merge rule) and
is checked against its region's local model; inconsistent regions are refitted and split (policy
A), regions whose primitive led both to the goal and elsewhere are split by the reward (policy B),
and, beyond the paper, states are split where the returns that followed a primitive differ (the
value split, after U-Tree), where a sensor output's motion reverses or stops (the motion split,
`issrl.segmentation.motion`) or where two primitives' fitted returns tie (the tie split,
`issrl.segmentation.tie`). The splitting itself is `issrl.segmentation.Segmentation`'s.

The tie split acts once the task pays while it goes on under the environment's rewards
(`FinishedTrial.paying`, set where `QValues.optimism` is: CartPole's +1 a step; not MountainCar's or
Acrobot's costs, where ties and holding the value split back both cost the goal, F51). It is then
tried at the end of a trial after policy B and before the value and motion splits, and those two
hold back in a state until two of its primitives have the visits the tie's test needs: left free,
the value and motion splits cut in the first trials and leave each state to one primitive under
greedy choice, and no state then gathers the visits of two (docs/research-log.md F51, F53).
While the space is one state and its record already shows a tie (`Segmentation.tie_in_sight`),
exploration makes up the visits the first tie's test lacks (`lacking`): greedy choice would keep
that one state to the primitive that fails slowest, and the first cut would wait for chance tries
of the other, hundreds of trials on some seeds (F57); where no tie is in sight (the step into a
pit) nothing is forced (F61).

A control step across a visibility change (an object appears or is lost: the +-L jump) is no
gradient and is not stored (docs/design.md); it also breaks a gradient window's run.

Left unset, the merge radius and policy A's variance threshold follow the data of the first trial
(`issrl.learner.scales`); until then nothing merges and nothing splits by prediction. While the
space is still one state, a trial that adds no datum halves a data-scaled merge radius: at that
radius the data hold nothing more to split (CartPole's trials of ten steps, docs/research-log.md
F43).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any, ClassVar

import numpy as np

from issrl.learner.checks import check_count, check_non_negative, check_positive, check_range, is_count
from issrl.learner.gradients import GradientWindow
from issrl.learner.rewards import Rewards
from issrl.learner.scales import Scales, scales_from_steps
from issrl.learner.states import BuildContext, FinishedTrial, LocalModels
from issrl.segmentation.datastore import DataStore
from issrl.segmentation.segmentation import SPLIT_POLICIES, Segmentation
from issrl.segmentation.transfer import count_matrix

__all__ = ["SegmentationConfig", "SegmentedStates"]


@dataclass(frozen=True)
class SegmentationConfig:
    """Settings of the paper's segmentation (4.1-4.2): the data, the split policies and their tests.

    Thresholds are in the weighted norm of the task's facts (`TaskFacts`), gradients per second."""

    strategy: ClassVar[str] = "segmentation"
    local_models: ClassVar[bool] = True
    saved: ClassVar[bool] = True

    split_by: tuple[str, ...] = ("motion", "reward", "value", "tie")
    """The policies that split states (`issrl.segmentation.SPLIT_POLICIES`): the paper's
    "prediction" (A: a primitive's local model misfits) and "reward" (B: a primitive led both to
    the goal and elsewhere); beyond it "value" (the returns that followed a primitive differ
    between the halves, after U-Tree) and "motion" (a sensor output's motion reverses, or a
    primitive's motion of it stops, across a threshold) and "tie" (two primitives' fitted returns
    tie along a hyperplane; it acts once the task pays while it goes on under the environment's
    rewards, `FinishedTrial.paying`)."""
    eps: float | None = None
    """Similarity threshold of the merge rule (4.1); None: from the first trial's steps
    (`issrl.learner.scales`)."""
    beta: float = 0.7
    """Share of the stored gradient kept on a merge (4.1): sdot_i <- (1 - beta) sdot_j + beta sdot_i."""
    max_data: int = 100_000
    """Hard bound on stored data; beyond it every observation merges into its nearest datum."""
    variance_threshold: float | None = None
    """Policy A: a region splits while some primitive's unbiased residual variance exceeds this;
    None: from the first trial's gradients (`issrl.learner.scales`)."""
    prediction_factor: float = 9.0
    """A datum whose squared prediction error exceeds prediction_factor x variance_threshold marks
    its region for refitting."""
    min_model_data: int | None = None
    """Data of one primitive in one region that its local model needs; None: 2 (dim + 1). Never
    below dim + 2, where the unbiased residual variance first exists (`model_data`)."""
    min_region_data: int = 24
    """No split leaves a region with fewer data: splitting settles."""
    min_outcome_support: int = 3
    """Policy B needs this many goal and this many other outcomes of one primitive in a region;
    the value split this many returns on each side."""
    min_goal_share_gap: float = 0.3
    """Policy B keeps a split only if the halves' goal shares differ by at least this much."""
    value_split_p: float = 0.01
    """The value split keeps a split when a Kolmogorov-Smirnov test on the halves' mean returns per
    datum gives p <= this; the tie split's F-test level, and the level at which a feature enters a
    tie's direction."""
    max_states: int = 300
    """The partition never grows past this many states."""

    def __post_init__(self) -> None:
        split_by = tuple(self.split_by) if isinstance(self.split_by, list | tuple) else (self.split_by,)
        unknown = [p for p in split_by if p not in SPLIT_POLICIES]
        if unknown or len(set(split_by)) != len(split_by):
            raise ValueError(f"split_by={self.split_by!r} must list distinct policies of {list(SPLIT_POLICIES)}")
        object.__setattr__(self, "split_by", split_by)
        for name in ("eps", "variance_threshold"):
            if getattr(self, name) is not None:
                check_positive(name, getattr(self, name), " or None")
        check_range("beta", self.beta, 0.0, 1.0, open_ends=True)
        check_positive("prediction_factor", self.prediction_factor)
        if self.min_model_data is not None and (not is_count(self.min_model_data) or self.min_model_data < 1):
            raise ValueError(f"min_model_data={self.min_model_data!r} must be a positive integer or None")
        for name in ("max_data", "min_region_data", "min_outcome_support", "max_states"):
            check_count(name, getattr(self, name))
        check_non_negative("min_goal_share_gap", self.min_goal_share_gap)
        check_range("value_split_p", self.value_split_p, 0.0, 1.0, open_ends=True)

    def model_data(self, dim: int) -> int:
        """Data of one primitive in one region that its local model needs, for `dim` features.

        >>> SegmentationConfig().model_data(5), SegmentationConfig(min_model_data=3).model_data(5)
        (12, 7)
        """
        return max(self.min_model_data or 2 * (dim + 1), dim + 2)

    def check_with(self, rewards: Rewards) -> None:
        """Any rewards serve."""

    def to_dict(self) -> dict[str, Any]:
        return {"strategy": self.strategy, **asdict(self)}

    def build(self, context: BuildContext) -> SegmentedStates:
        return SegmentedStates(self, context)


class SegmentedStates:
    """The paper's state space: the data store, its segmentation, and the thresholds in use."""

    def __init__(self, config: SegmentationConfig, context: BuildContext) -> None:
        self.config = config
        self.context = context
        self.lost = context.facts.lost
        self.gradients = GradientWindow(context.facts.gradient_window, context.facts.dt_s)
        self.scales: Scales | None = None
        """The data-scaled thresholds, once the first trial has given them (unset settings only)."""
        self._moves: list[np.ndarray] = []
        """The control steps of the trial in progress, while the thresholds are not yet known."""
        self._data_after_trial = 0
        """The data stored when the last trial ended (a trial that adds none may refine the radius)."""
        self.paying = False
        """Whether the task has paid while it went on, as the last trial told (`FinishedTrial.paying`,
        which never goes back): the tie split acts. Not saved: a resumed run's next trial tells it."""
        self.tie_in_sight = False
        """Whether, at the last trial's end, the space was one state whose record shows a tie
        (`Segmentation.tie_in_sight`) while the tie split acts: `lacking` then counts (saved)."""
        self.splits = {"A": 0, "B": 0, "V": 0, "M": 0, "T": 0}
        """Splits made so far by policy A (prediction), B (reward), the value, motion and tie
        splits, for diagnosis (not saved)."""
        store = DataStore(context.norm.weights, context.n_primitives, self._in_use().eps, config.beta, config.max_data)
        self._over(store)

    def _over(self, store: DataStore) -> None:
        """Segment `store` from now on."""
        cfg, used = self.config, self._in_use()
        self.store = store
        self.segmentation = Segmentation(
            store,
            variance_threshold=used.variance_threshold,
            prediction_threshold=cfg.prediction_factor * used.variance_threshold,
            min_model_data=cfg.model_data(store.dim),
            min_region_data=cfg.min_region_data,
            min_outcome_support=cfg.min_outcome_support,
            min_goal_share_gap=cfg.min_goal_share_gap,
            max_states=cfg.max_states,
            rng=self.context.rng,
            split_by=cfg.split_by,
            value_split_p=cfg.value_split_p,
            fit_models="prediction" in cfg.split_by or self.context.models_read,
        )

    # ------------------------------------------------------------------ thresholds
    def _known(self) -> Scales | None:
        """The merge radius and variance threshold: the settings', or the data-scaled ones once
        the first trial has given them; None until both are known."""
        cfg = self.config
        if cfg.eps is not None and cfg.variance_threshold is not None:
            return Scales(cfg.eps, cfg.variance_threshold)
        return self.scales

    def _in_use(self) -> Scales:
        """The thresholds applied: the known ones, else the settings given and, for an unset one,
        0 (nothing merges) or infinity (nothing splits by prediction) until the first trial."""
        known = self._known()
        if known is not None:
            return known
        cfg = self.config
        return Scales(cfg.eps if cfg.eps is not None else 0.0,
                      cfg.variance_threshold if cfg.variance_threshold is not None else math.inf)

    def _resolve_scales(self) -> None:
        """After a trial, the data-scaled thresholds from its steps (unset settings only)."""
        cfg = self.config
        steps = np.array(self._moves).reshape(-1, self.context.dim)
        found = scales_from_steps(steps, self.context.norm.weights, self.context.facts.dt_s)
        if found is None:
            return
        self.scales = Scales(
            cfg.eps if cfg.eps is not None else found.eps,
            cfg.variance_threshold if cfg.variance_threshold is not None else found.variance_threshold,
        )
        used = self._in_use()
        self.store.eps = used.eps
        self.segmentation.rescale(used.variance_threshold, cfg.prediction_factor * used.variance_threshold)

    def _refine_merge_radius(self) -> None:
        """Halve the data-scaled merge radius (the module docstring's rule)."""
        assert self.scales is not None
        self.scales = Scales(self.scales.eps / 2.0, self.scales.variance_threshold)
        self.store.eps = self.scales.eps

    # ------------------------------------------------------------------ the StateSpace protocol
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
        if self._known() is None:
            self._moves.append(s_next - s)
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

    def reweigh(self) -> None:
        self.segmentation.reweigh(self.context.norm.weights)

    def end_trial(self, trial: FinishedTrial) -> None:
        """The tie split's step returns, the value split's returns for each action's data (last
        action first), and the data-scaled thresholds while they are not known."""
        self.paying = trial.paying
        if "tie" in self.config.split_by and trial.step_returns:
            indices, values = zip(*trial.step_returns)
            self.store.record_step_returns(np.array(indices), np.array(values))
        if "value" in self.config.split_by:
            for data, value in zip(reversed(trial.data), reversed(trial.returns)):
                if data:
                    self.store.record_return(np.array(data), value)
        if self._known() is None:
            self._resolve_scales()
        elif self.config.eps is None and self.n_states == 1 and self.store.n == self._data_after_trial:
            self._refine_merge_radius()
        self._data_after_trial = self.store.n
        self._moves = []

    def resegment(self, end_of_trial: bool) -> np.ndarray | None:
        """Policy B, the tie split where it acts, the value split and the motion split (at the end
        of a trial, when outcomes are known), then policy A (4.2); the module docstring says
        which states the value and motion splits hold back from."""
        segmentation = self.segmentation
        old_labels = segmentation.labels[: self.store.n].copy()
        n_old = segmentation.n_states
        splits = []
        tying = self.paying and "tie" in self.config.split_by
        if end_of_trial:
            splits = segmentation.reward_resegment()
            held: set[int] = set()
            if tying:
                tied = segmentation.tie_resegment(skip={split.parent for split in splits})
                held = {split.parent for split in splits + tied} | segmentation.tie_unready()
                splits += tied
            valued = segmentation.value_resegment(skip=held)
            splits += valued + segmentation.motion_resegment(skip={split.parent for split in valued} | held)
        splits += segmentation.resegment()
        if end_of_trial:
            self.tie_in_sight = tying and segmentation.n_states == 1 and segmentation.tie_in_sight(0)
        if not splits:
            return None
        for split in splits:
            self.splits[split.policy] += 1
        return count_matrix(old_labels, segmentation.labels[: self.store.n], n_old, segmentation.n_states)

    def lacking(self, state: int) -> np.ndarray | None:
        """While the space is one state whose record shows a tie (`tie_in_sight`), the visits each
        primitive lacks for the tie's test (`Segmentation.tie_shortfall`); None otherwise (the
        module docstring)."""
        if self.segmentation.n_states > 1 or not self.tie_in_sight:
            return None
        return self.segmentation.tie_shortfall(state)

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

    def data(self) -> tuple[np.ndarray, np.ndarray]:
        n = self.store.n
        return self.store.s[:n], self.segmentation.labels[:n]

    # ------------------------------------------------------------------ persistence
    def state_arrays(self) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        arrays, document = self.segmentation.state_arrays()
        document["scales"] = None if self.scales is None else asdict(self.scales)
        document["tie_in_sight"] = self.tie_in_sight
        return {**self.store.arrays(), **arrays}, document

    def restore(self, arrays: dict[str, np.ndarray], document: dict[str, Any]) -> None:
        if document.get("scales") is not None:
            self.scales = Scales(**document["scales"])
        cfg, context = self.config, self.context
        store = DataStore.from_arrays(arrays, context.norm.weights, context.n_primitives, self._in_use().eps, cfg.beta,
                                      cfg.max_data)
        self._over(store)
        self._data_after_trial = store.n  # a model is saved between trials
        self.tie_in_sight = bool(document.get("tie_in_sight", False))
        self.segmentation.restore(arrays, document)

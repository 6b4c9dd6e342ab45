"""Incremental segmentation of the sensor space into states, section 4.2.

Over 400 lines: one class, because every split policy reads and rewrites the same labels, local
models and motion-cut sides that the NN lookup classifies by; the tests of a split's halves live in
`halves.py` and `motion.py`.

One partition of sensor space is shared by every primitive (Q-learning needs states that do not
depend on the action; docs/design.md). Each stored datum belongs to one state; a state is the
set of sensor outputs whose nearest stored representative belongs to it (NN classification, as in
the paper). States split, one region at a time, by:

- policy A (prediction): for some primitive with more than `min_model_data` data in the region,
  the unbiased residual variance of its local linear model exceeds `variance_threshold`; the
  region's data are divided in two by 2-means in the weighted norm, and both halves are examined
  again (the paper's steps 1-3 and Fig. 2);
- policy B (reward): the same primitive from the region led both to the goal and elsewhere, each
  at least `min_outcome_support` times; the region's data are divided by 2-means seeded at the
  centroids of the goal-leading and of the other data, and the split is kept only if the halves
  differ in how often that primitive reached the goal;
- beyond the paper, the value split (after U-Tree: the returns that followed one primitive differ
  between the halves), the motion split (a sensor output's motion reverses or a primitive's
  motion of it stops across a threshold, `issrl.segmentation.motion`) and the tie split (two
  primitives' fitted returns tie along a hyperplane, `issrl.segmentation.tie`).

Re-segmentation is incremental: a new datum whose gradient its region's model mispredicts by more
than `prediction_threshold` (or a region whose primitive has gathered enough data for a first or a
refreshed model) marks only that region for refitting; `resegment()` then refits and splits the
marked regions. A split never produces a region with fewer than `min_region_data` data, so
splitting settles once every region is either consistent or too small to divide.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.cluster.vq import kmeans2
from scipy.spatial import cKDTree

from issrl.segmentation.datastore import DataStore
from issrl.segmentation.halves import goal_shares_differ, returns_differ
from issrl.segmentation.local_model import LocalModel, fit_local_model
from issrl.segmentation.motion import AxisCut, CutSide, best_motion_cut
from issrl.segmentation.nearest import IncrementalNearest
from issrl.segmentation.tie import Tie, fit_tie

__all__ = ["SPLIT_POLICIES", "Segmentation", "Split"]

SPLIT_POLICIES = ("prediction", "reward", "value", "motion", "tie")
"""The paper's two split policies, A (prediction) and B (reward), and, beyond the paper, "value"
(V, after U-Tree: the returns that followed one primitive differ between the halves; it needs the
returns recorded per datum, `DataStore.record_return`) and "motion" (M: a sensor output moves one
way on one side of a threshold and the other way on the other, or a primitive moves it on one
side and not on the other, `issrl.segmentation.motion`) and "tie" (T: two primitives' fitted
returns tie, `issrl.segmentation.tie`; it needs the step returns recorded per datum,
`DataStore.record_step_returns`)."""

TIE_VISITS = 60
"""The tie split tests two primitives in a state once each has this many visits per fitted
coefficient (dim + 1) there (docs/research-log.md F51; 90 without the first tie's tries, F55, was
not better; 60 with them, F61)."""


@dataclass(frozen=True)
class Split:
    """One re-segmentation step: `parent` kept some of its data, `child` is the new state."""

    parent: int
    child: int
    policy: str  # "A" (prediction), "B" (reward), "V" (value), "M" (motion) or "T" (tie)


class Segmentation:
    """States of the sensor space built from the data store.

    Args:
        store: the data store (section 4.1) whose data are the representatives.
        variance_threshold: policy A threshold on the unbiased residual variance (weighted units^2 / s^2).
        prediction_threshold: squared prediction error (weighted, per component) that marks a region.
        min_model_data: a primitive's local model is fitted from this many data in a region
            (at least dim + 2, so that the unbiased variance exists; `issrl.learner.SegmentationConfig.model_data` decides it).
        min_region_data: no split leaves a region with fewer data.
        min_outcome_support: policy B needs this many goal and this many other outcomes.
        min_goal_share_gap: policy B keeps a split only if the halves' goal shares differ this much.
        max_states: the partition never grows past this many states.
        rng: the owner's random generator (2-means initialisation).
        split_by: the policies that split states (`SPLIT_POLICIES`): "prediction" (A) and
            "reward" (B), the paper's two, and "value", "motion" and "tie" beyond it. Without
            "prediction" a misfit no longer splits a state; the local models are still fitted if
            `fit_models`.
        value_split_p: the value split (policy "value") keeps a split when a two-sample
            Kolmogorov-Smirnov test on the halves' mean returns per datum (one primitive) gives a
            p-value at most this (McCallum's U-Tree test, on the halves of 2-means); the tie
            split when its F-test gives a p-value at most this, along the features whose two
            slopes differ at this level.
        fit_models: whether local models are fitted at all. Without policy A and without eq. 2
            (the primitive action mode) nothing reads them, and fitting them was the largest
            part of the learner's time per step.
    """

    def __init__(
        self,
        store: DataStore,
        variance_threshold: float,
        prediction_threshold: float,
        min_model_data: int,
        min_region_data: int,
        min_outcome_support: int,
        min_goal_share_gap: float,
        max_states: int,
        rng: np.random.Generator,
        split_by: tuple[str, ...] = SPLIT_POLICIES,
        value_split_p: float = 0.01,
        fit_models: bool = True,
    ) -> None:
        self.store = store
        self.variance_threshold = variance_threshold
        self.prediction_threshold = prediction_threshold
        if min_model_data < store.dim + 2:
            raise ValueError(f"min_model_data={min_model_data} is below dim + 2 = {store.dim + 2}: no unbiased variance")
        self.min_model_data = min_model_data
        self.min_region_data = min_region_data
        self.min_outcome_support = min_outcome_support
        self.min_goal_share_gap = min_goal_share_gap
        self.max_states = max_states
        self.rng = rng
        unknown = sorted(set(split_by) - set(SPLIT_POLICIES))
        if unknown:
            raise ValueError(f"split_by has unknown policies {unknown}; known: {list(SPLIT_POLICIES)}")
        self.split_by = tuple(split_by)
        if "prediction" in self.split_by and not fit_models:
            raise ValueError("policy A (prediction) splits by the local models: it needs fit_models=True")
        self.fit_models = fit_models
        self.value_split_p = value_split_p
        self._value_checked: dict[tuple[int, int], int] = {}
        self.labels = np.empty(len(store.s), dtype=np.int64)
        self.n_states = 1
        self._index = IncrementalNearest(store.dim)
        self._models: dict[tuple[int, int], LocalModel] = {}
        self._fitted_size: dict[tuple[int, int], int] = {}
        self._model_data = np.zeros((1, store.n_primitives), dtype=np.int64)
        self._dirty: set[int] = set()
        self._reward_checked: dict[tuple[int, int], int] = {}
        self._centroids: dict[int, np.ndarray] = {}
        self._sides: list[tuple[CutSide, ...]] = [()]
        self._sides_flat: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None
        self._tie_axes = np.zeros((0, store.dim))
        """The tie cuts' unit directions in scaled coordinates: a cut side's axis dim + k is the
        projection on row k (`_augmented`)."""
        self._tie_checked: dict[tuple[int, int], int] = {}
        self._last_query: tuple[tuple[int, bytes], tuple[tuple[np.ndarray, np.ndarray], int]] | None = None

    # ------------------------------------------------------------------ lookups
    def _neighbours(self, s: np.ndarray) -> tuple[tuple[np.ndarray, np.ndarray], int]:
        """Representatives within the merge radius of s, and the nearest representative (-1: none).

        Cached for the last point: the control loop classifies s' and then stores it.
        """
        scaled = self.store.scaled(s)
        key = (self._index.version, scaled.tobytes())
        if self._last_query is None or self._last_query[0] != key:
            distances, ids = self._index.within(scaled, self.store.eps)
            nearest = int(ids[np.argmin(distances)]) if len(ids) else self._index.nearest(scaled)[1]
            self._last_query = (key, ((distances, ids), nearest))
        return self._last_query[1]

    def classify(self, s: np.ndarray) -> int:
        """The state of a sensor output: the state of its nearest stored representative (NN, as in
        section 4.1), among the states whose motion cuts it is on (`cut_sides`, beyond the paper).

        A motion split's threshold binds where no datum was when it was made: without it, a place
        first visited later would take the state of its nearest datum, which can lie across the
        cut (MountainCar: the velocity's sign cut by the first trial's data, crossed by the
        faster swings of the next; docs/research-log.md, "The motion split's cuts bind"). Every place is on
        the sides of some state with data: a motion split divides one state's data between its
        two sides, and every later split divides a state's data between states with its sides.
        """
        _, nearest = self._neighbours(s)
        if nearest < 0:
            return 0
        state = int(self.labels[nearest])
        if not self._sides[state]:
            return state
        scaled = self.store.scaled(np.asarray(s, dtype=np.float64))
        allowed = self._states_on_sides(self._augmented(scaled))
        if allowed[state]:
            return state
        return self._nearest_allowed(scaled, allowed)

    def _augmented(self, scaled: np.ndarray) -> np.ndarray:
        """Scaled coordinates followed by their projections on the tie cuts' directions: the
        axes the cut sides are on."""
        if not len(self._tie_axes):
            return scaled
        return np.concatenate([scaled, scaled @ self._tie_axes.T], axis=-1)

    def classify_many(self, points: np.ndarray) -> np.ndarray:
        """`classify` of each row of `points` at once (one k-d tree over the representatives)."""
        n = self.store.n
        if n == 0:
            return np.zeros(len(points), dtype=np.int64)
        scaled = self.store.scaled(np.asarray(points, dtype=np.float64))
        _, nearest = cKDTree(self.store.scaled(self.store.s[:n])).query(scaled)
        states = self.labels[np.asarray(nearest, dtype=np.int64)].astype(np.int64)
        augmented = self._augmented(scaled)
        for row in np.flatnonzero(~self._on_sides(states, augmented)):
            states[row] = self._nearest_allowed(scaled[row], self._states_on_sides(augmented[row]))
        return states

    def cut_sides(self, state: int) -> tuple[CutSide, ...]:
        """The sides of the motion and tie cuts that bind a state: its own and its ancestors'
        (`classify`; a tie cut's axis is dim + k, the k-th of `tie_directions`)."""
        return self._sides[state]

    def tie_directions(self) -> np.ndarray:
        """The tie cuts' unit directions in the scaled sensor space, a row each."""
        return self._tie_axes.copy()

    def _on_sides(self, states: np.ndarray, scaled: np.ndarray) -> np.ndarray:
        """Whether each scaled point is on the cut sides of the state beside it."""
        side_states, axes, thresholds, beyond = self._side_table()
        on = np.ones(len(states), dtype=bool)
        for state in np.unique(side_states):
            rows = states == state
            if rows.any():
                of_state = side_states == state
                on[rows] = np.all((scaled[rows][:, axes[of_state]] > thresholds[of_state]) == beyond[of_state], axis=1)
        return on

    def _states_on_sides(self, scaled: np.ndarray) -> np.ndarray:
        """Whether one scaled point is on every cut side of each state, all states at once (a state
        with no sides allows every point)."""
        side_states, axes, thresholds, beyond = self._side_table()
        off = (scaled[axes] > thresholds) != beyond
        return np.bincount(side_states[off], minlength=self.n_states) == 0

    def _side_table(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Every state's cut sides as flat arrays (state, axis, threshold, beyond), laid out again
        after a split or a restore."""
        if self._sides_flat is None:
            rows = [(state, side.axis, side.threshold, side.beyond) for state, sides in enumerate(self._sides)
                    for side in sides]
            states, axes, thresholds, beyond = zip(*rows) if rows else ((), (), (), ())
            self._sides_flat = (np.array(states, dtype=np.int64), np.array(axes, dtype=np.int64),
                                np.array(thresholds, dtype=np.float64), np.array(beyond, dtype=bool))
        return self._sides_flat

    def _nearest_allowed(self, scaled: np.ndarray, allowed: np.ndarray) -> int:
        """The state of the nearest datum among the `allowed` states (`_states_on_sides`)."""
        rows = np.flatnonzero(allowed[self.labels[: self.store.n]])
        distances = np.sum((self.store.scaled(self.store.s[rows]) - scaled) ** 2, axis=1)
        return int(self.labels[rows[int(np.argmin(distances))]])

    def members(self, state: int) -> np.ndarray:
        """Indices of the data that belong to a state."""
        return np.flatnonzero(self.labels[: self.store.n] == state)

    def representative(self, state: int) -> np.ndarray:
        """The centroid of a state's data, the target s_d of eq. 2."""
        if state not in self._centroids:
            members = self.members(state)
            self._centroids[state] = self.store.s[members].mean(axis=0) if len(members) else np.zeros(self.store.dim)
        return self._centroids[state]

    def model(self, state: int, primitive: int) -> LocalModel | None:
        """The local model of a primitive in a state, if one has been fitted."""
        return self._models.get((state, primitive))

    # ------------------------------------------------------------------ data
    def add(self, primitive: int, s: np.ndarray, sdot: np.ndarray, state: int | None = None) -> tuple[int, int]:
        """Store one observation (merge rule) and check it against its region's model.

        Args:
            primitive, s, sdot: the observation (m_j, s_j, sdot_j).
            state: `classify(s)` if the caller already knows it.

        Returns:
            (datum index, state of the datum).
        """
        candidates, nearest = self._neighbours(s)
        if state is None:
            state = self.classify(s)
        index, merged = self.store.observe(primitive, s, sdot, candidates)
        if not merged:
            if index >= len(self.labels):
                self.labels = np.concatenate([self.labels, np.empty_like(self.labels)])
            self.labels[index] = state
            self._index.add(self.store.scaled(s), index)
            self._model_data[state, primitive] += 1
            self._centroids.pop(state, None)
        state = int(self.labels[index])
        if not self.fit_models:
            return index, state
        key = (state, primitive)
        model = self._models.get(key)
        count = self._model_data[state, primitive]
        if model is None:
            if count >= self.min_model_data and self._fitted_size.get(key, 0) < count:
                self._dirty.add(state)
        elif count >= 2 * self._fitted_size.get(key, 0):
            self._dirty.add(state)
        else:
            error = (np.asarray(sdot) - model.predict(s)) * self.store.weights
            if float(error @ error) / self.store.dim > self.prediction_threshold:
                self._dirty.add(state)
        return index, state

    def rescale(self, variance_threshold: float, prediction_threshold: float) -> None:
        """Take new thresholds (data-scaled ones, `issrl.learner.scales`) and mark every state for
        refitting, so the next `resegment` examines them all under the new thresholds."""
        self.variance_threshold = variance_threshold
        self.prediction_threshold = prediction_threshold
        self._dirty.update(range(self.n_states))

    def reweigh(self, weights: np.ndarray) -> None:
        """Measure in the norm with `weights` from now on (read from the data,
        `issrl.learner.norm`): the data and the motion cuts' thresholds are re-indexed in it, and
        every state is marked for refitting, as `rescale` does."""
        old = self.store.weights
        ratio = np.divide(weights, old, out=np.ones(len(old)), where=old > 0)  # no cut is made where a weight is 0
        store = self.store
        store.reweigh(weights)
        self._index = IncrementalNearest(store.dim)
        for i in range(store.n):
            self._index.add(store.scaled(store.s[i]), i)
        dim = store.dim
        factor = np.ones(dim + len(self._tie_axes))
        factor[:dim] = ratio
        if len(self._tie_axes):  # a tie's direction turns in the new norm, and its unit length changes
            turned = self._tie_axes / ratio
            lengths = np.linalg.norm(turned, axis=1)
            self._tie_axes = turned / lengths[:, None]
            factor[dim:] = 1.0 / lengths
        self._sides = [tuple(CutSide(side.axis, side.threshold * float(factor[side.axis]), side.beyond) for side in sides)
                       for sides in self._sides]
        self._sides_flat = None
        self._last_query = None
        self._dirty.update(range(self.n_states))

    # ------------------------------------------------------------------ persistence
    def state_arrays(self) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """What `restore` needs besides the data store: arrays, and plain JSON-ready values."""
        keys = sorted(self._models)
        dim = self.store.dim
        arrays = {
            "labels": self.labels[: self.store.n].copy(),
            "model_keys": np.array(keys, dtype=np.int64).reshape(-1, 2),
            "model_coef": np.array([self._models[k].coef for k in keys]).reshape(-1, dim, dim),
            "model_intercept": np.array([self._models[k].intercept for k in keys]).reshape(-1, dim),
            "model_variance": np.array([self._models[k].residual_variance for k in keys], dtype=np.float64),
            "model_n": np.array([self._models[k].n_data for k in keys], dtype=np.int64),
            "tie_axes": self._tie_axes.copy(),
        }
        values = {
            "n_states": self.n_states,
            "fitted_size": [[k[0], k[1], v] for k, v in sorted(self._fitted_size.items())],
            "reward_checked": [[k[0], k[1], v] for k, v in sorted(self._reward_checked.items())],
            "value_checked": [[k[0], k[1], v] for k, v in sorted(self._value_checked.items())],
            "tie_checked": [[k[0], k[1], v] for k, v in sorted(self._tie_checked.items())],
            "dirty": sorted(self._dirty),
            "cut_sides": [[[side.axis, side.threshold, side.beyond] for side in sides] for sides in self._sides],
        }
        return arrays, values

    def restore(self, arrays: dict[str, np.ndarray], values: dict[str, Any]) -> None:
        """Take back the state of `state_arrays` over this object's (already restored) store.

        The NN index is rebuilt by inserting the data in their original order, so its rebuild
        schedule, and with it every later answer, is the one the saved object would have had.
        """
        store = self.store
        n, n_states = store.n, int(values["n_states"])
        labels = np.asarray(arrays["labels"], dtype=np.int64)
        primitives = store.primitive[:n]
        if labels.shape != (n,) or (n and (labels.min() < 0 or labels.max() >= n_states)):
            raise ValueError(f"saved labels do not fit {n} data in {n_states} states")
        saved_sides = values["cut_sides"]
        if len(saved_sides) != n_states:
            raise ValueError(f"saved cut sides for {len(saved_sides)} states, not {n_states}")
        self.labels = np.concatenate([labels, np.empty(max(0, len(store.s) - n), dtype=np.int64)])
        for i in range(n):
            self._index.add(store.scaled(store.s[i]), i)
        self.n_states = n_states
        self._model_data = np.zeros((n_states, store.n_primitives), dtype=np.int64)
        np.add.at(self._model_data, (labels, primitives), 1)
        for (state, m), coef, intercept, variance, n_fit in zip(
            arrays["model_keys"], arrays["model_coef"], arrays["model_intercept"], arrays["model_variance"], arrays["model_n"]
        ):
            self._models[(int(state), int(m))] = LocalModel(coef, intercept, float(variance), int(n_fit))
        self._fitted_size = {(int(a), int(b)): int(v) for a, b, v in values["fitted_size"]}
        self._reward_checked = {(int(a), int(b)): int(v) for a, b, v in values["reward_checked"]}
        self._value_checked = {(int(a), int(b)): int(v) for a, b, v in values["value_checked"]}
        self._tie_checked = {(int(a), int(b)): int(v) for a, b, v in values.get("tie_checked", [])}
        tie_axes = np.asarray(arrays.get("tie_axes", np.zeros((0, store.dim))), dtype=np.float64)
        if tie_axes.ndim != 2 or tie_axes.shape[1] != store.dim:
            raise ValueError(f"saved tie directions have shape {tie_axes.shape}, expected (k, {store.dim})")
        self._tie_axes = tie_axes
        self._dirty = {int(k) for k in values["dirty"]}
        self._sides = [tuple(CutSide(int(axis), float(threshold), bool(beyond)) for axis, threshold, beyond in sides)
                       for sides in saved_sides]
        axes = [side.axis for sides in self._sides for side in sides]
        if axes and not 0 <= min(axes) <= max(axes) < store.dim + len(tie_axes):
            raise ValueError(f"saved cut sides name axes {min(axes)}-{max(axes)}, beyond the {store.dim} features "
                             f"and {len(tie_axes)} tie directions")
        self._sides_flat = None

    # ------------------------------------------------------------------ re-segmentation
    def _fit(self, state: int, members: np.ndarray) -> list[LocalModel]:
        """(Re)fit every primitive's model of a state; return the fitted models."""
        store = self.store
        fitted = []
        primitives = store.primitive[members]
        for m in range(store.n_primitives):
            key = (state, m)
            rows = members[primitives == m]
            self._fitted_size[key] = len(rows)
            model = None
            if len(rows) >= self.min_model_data:
                model = fit_local_model(store.s[rows], store.sdot[rows], store.weights, store.count[rows])
            if model is None:
                self._models.pop(key, None)
            else:
                self._models[key] = model
                fitted.append(model)
        return fitted

    def resegment(self) -> list[Split]:
        """Refit the marked regions and split those whose models are inconsistent (policy A)."""
        splits: list[Split] = []
        queue = sorted(self._dirty)
        self._dirty.clear()
        while queue:
            state = queue.pop(0)
            members = self.members(state)
            models = self._fit(state, members)
            if "prediction" not in self.split_by:
                continue
            if not any(model.residual_variance > self.variance_threshold for model in models):
                continue
            halves = self._two_means(members, seeds=None)
            if halves is None:
                continue
            child = self._apply_split(state, halves[1])
            splits.append(Split(state, child, "A"))
            queue.extend([state, child])
        return splits

    def reward_resegment(self) -> list[Split]:
        """Split regions where one primitive led both to the goal and elsewhere (policy B)."""
        store = self.store
        splits: list[Split] = []
        if "reward" not in self.split_by:
            return splits
        n, n_primitives = store.n, store.n_primitives
        goal, other = store.goal_count[:n], store.other_count[:n]
        labels, primitives = self.labels[:n], store.primitive[:n]
        # Outcome totals per (state, primitive) in one pass; only pairs with support are examined.
        pair = labels * n_primitives + primitives
        size = self.n_states * n_primitives
        goals_by = np.bincount(pair, weights=goal, minlength=size)
        others_by = np.bincount(pair, weights=other, minlength=size)
        candidates = np.flatnonzero(np.minimum(goals_by, others_by) >= self.min_outcome_support)
        split_states: set[int] = set()
        for flat in candidates:
            state, m = divmod(int(flat), n_primitives)
            if state in split_states:
                continue
            if not self._due((state, m), int(goals_by[flat] + others_by[flat]), self._reward_checked):
                continue
            rows = np.flatnonzero(pair == flat)
            halves = self._halves_seeded_by(state, rows, goal[rows] > other[rows])
            if halves is None:
                continue
            in_second = np.isin(rows, halves[1])
            table = [[int(goal[rows[side]].sum()), int(other[rows[side]].sum())] for side in (~in_second, in_second)]
            if not goal_shares_differ(table, self.min_goal_share_gap):
                continue
            splits.append(self._keep_split(state, halves, "B", split_states))
        return splits

    def value_resegment(self, skip: set[int] | None = None) -> list[Split]:
        """Split regions where the returns that followed one primitive differ between the halves
        (the value split, beyond the paper; after McCallum's U-Tree), none of the states in `skip`.

        For each (state, primitive) with returns recorded at `min_outcome_support` data or more,
        the state's data are divided by 2-means seeded at the centroids of that primitive's data
        with returns above and not above their median; the split is kept if the halves' mean
        returns per datum differ by a two-sample Kolmogorov-Smirnov test at `value_split_p`.
        """
        store = self.store
        splits: list[Split] = []
        if "value" not in self.split_by:
            return splits
        n, n_primitives = store.n, store.n_primitives
        labels, primitives, counts = self.labels[:n], store.primitive[:n], store.return_count[:n]
        pair = np.where(counts > 0, labels * n_primitives + primitives, -1)
        support_by = np.bincount(pair[pair >= 0], weights=counts[pair >= 0], minlength=self.n_states * n_primitives)
        data_by = np.bincount(pair[pair >= 0], minlength=self.n_states * n_primitives)
        split_states: set[int] = set(skip or ())
        for flat in np.flatnonzero(data_by >= 2 * self.min_outcome_support):
            state, m = divmod(int(flat), n_primitives)
            if state in split_states:
                continue
            if not self._due((state, m), int(support_by[flat]), self._value_checked):
                continue
            rows = np.flatnonzero(pair == flat)
            mean_return = store.return_sum[rows] / counts[rows]
            halves = self._halves_seeded_by(state, rows, mean_return > np.median(mean_return))
            if halves is None:
                continue
            in_second = np.isin(rows, halves[1])
            if min(in_second.sum(), (~in_second).sum()) < self.min_outcome_support:
                continue
            if not returns_differ(mean_return[in_second], mean_return[~in_second], self.value_split_p):
                continue
            splits.append(self._keep_split(state, halves, "V", split_states))
        return splits

    def motion_resegment(self, skip: set[int]) -> list[Split]:
        """Split states where a sensor output's motion reverses or a primitive's motion of it stops
        (the motion split, beyond the paper; `issrl.segmentation.motion.best_motion_cut`), at most
        once each, none of the states in `skip`.

        A state is examined with 2 `min_region_data` data or more, each candidate needs that many
        (moving rates for a reversal, one primitive's data for a stop), and the cut is kept if
        both halves keep `min_region_data`.
        """
        splits: list[Split] = []
        store = self.store
        n = store.n
        if "motion" not in self.split_by or n == 0:
            return splits
        scale = np.median(np.abs(store.sdot[:n]), axis=0)
        least = 2 * self.min_region_data
        split_states = set(skip)
        for state in range(self.n_states):
            if state in split_states or self.n_states >= self.max_states:
                continue
            members = self.members(state)
            if len(members) < least:
                continue
            points = store.scaled(store.s[members])
            cut = best_motion_cut(points, store.sdot[members], store.primitive[members], store.n_primitives, scale, least)
            if cut is None:
                continue
            beyond = cut.beyond(points)
            halves = self._halves_if_large(members[~beyond], members[beyond])
            if halves is not None:
                splits.append(self._keep_split(state, halves, "M", split_states, cut))
        return splits

    def tie_resegment(self, skip: set[int]) -> list[Split]:
        """Split states where two primitives' fitted returns tie (the tie split, beyond the paper;
        `issrl.segmentation.tie`), at most once each, none of the states in `skip`.

        A pair of primitives is tested in a state once each has `TIE_VISITS` x (dim + 1) visits
        with step returns there, and again when the fewer of the two has grown by half; of the
        pairs whose F-test passes at `value_split_p` the one of smallest p divides the state's
        data, if both sides keep `min_region_data`, along the features whose slopes differ at that
        level (`fit_tie`). The cut binds along the tie's direction (`cut_sides`), as a motion
        split's does.
        """
        splits: list[Split] = []
        store = self.store
        n, dim, n_primitives = store.n, store.dim, store.n_primitives
        if "tie" not in self.split_by or n == 0:
            return splits
        support = self._tie_support()
        split_states = set(skip)
        for state in range(self.n_states):
            if state in split_states or self.n_states >= self.max_states:
                continue
            ready = np.flatnonzero(support[state] >= self._tie_need())
            best: Tie | None = None
            for i, a in enumerate(ready):
                for b in ready[i + 1:]:
                    key = (state, int(a) * n_primitives + int(b))
                    if not self._due(key, int(min(support[state, a], support[state, b])), self._tie_checked):
                        continue
                    tie = self._tie_between(state, int(a), int(b))
                    if tie is not None and tie.p <= self.value_split_p and (best is None or tie.p < best.p):
                        best = tie
            if best is None:
                continue
            tie = best
            halves = self._tie_halves(tie, self.members(state))
            if halves is None:
                continue
            length = float(np.linalg.norm(tie.direction))
            self._tie_axes = np.vstack([self._tie_axes, tie.direction / length])
            cut = AxisCut(dim + len(self._tie_axes) - 1, -tie.offset / length, 1.0)
            splits.append(self._keep_split(state, halves, "T", split_states, cut))
        return splits

    def tie_unready(self) -> set[int]:
        """The states in which fewer than two primitives have the tie split's visits
        (`tie_resegment`)."""
        return {int(s) for s in np.flatnonzero((self._tie_support() >= self._tie_need()).sum(axis=1) < 2)}

    def tie_in_sight(self, state: int) -> bool:
        """Whether the record of a state, short of the visits the tie's test needs, already shows
        two primitives' tie that would divide its data: `fit_tie` passes at `value_split_p` and
        both sides keep `min_region_data` (`tie_resegment`'s test and halves). Where one
        primitive's returns lie below the other's everywhere (a step into a pit), no tie is in
        sight, and exploration does not make up its visits (docs/research-log.md F61). False
        where no primitive lacks visits: the test itself has then been made (`tie_resegment`)."""
        if not self.tie_shortfall(state).any():
            return False
        support = self._tie_support()
        members = self.members(state)
        for a in range(self.store.n_primitives):
            for b in range(a + 1, self.store.n_primitives):
                if min(support[state, a], support[state, b]) <= self.store.dim + 1:
                    continue  # a line per primitive needs more visits than coefficients
                tie = self._tie_between(state, a, b)
                if tie is not None and tie.p <= self.value_split_p and self._tie_halves(tie, members) is not None:
                    return True
        return False

    def tie_shortfall(self, state: int) -> np.ndarray:
        """(n_primitives,) the visits with step returns each primitive still lacks in a state
        before its tie can be tested (`tie_resegment`), 0 where it has them."""
        return np.maximum(self._tie_need() - self._tie_support()[state], 0.0)

    def _tie_need(self) -> int:
        """The visits each of two primitives needs in a state before their tie is tested."""
        return TIE_VISITS * (self.store.dim + 1)

    def _tie_support(self) -> np.ndarray:
        """(n_states, n_primitives) visits with step returns of each primitive's data in each state."""
        store = self.store
        n, n_primitives = store.n, store.n_primitives
        counts = store.step_return_count[:n]
        pair = self.labels[:n] * n_primitives + store.primitive[:n]
        has = counts > 0
        support = np.bincount(pair[has], weights=counts[has], minlength=self.n_states * n_primitives)
        return support.reshape(self.n_states, n_primitives)

    def _tie_halves(self, tie: Tie, members: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """A state's `members` on either side of `tie` (beyond it second), or None if a side would
        hold fewer than `min_region_data`."""
        beyond = tie.beyond(self.store.scaled(self.store.s[members]))
        return self._halves_if_large(members[~beyond], members[beyond])

    def _tie_between(self, state: int, a: int, b: int) -> Tie | None:
        """`fit_tie` of primitives a and b over a state's data with step returns."""
        store = self.store
        n = store.n
        within = (self.labels[:n] == state) & (store.step_return_count[:n] > 0)
        sides = []
        for m in (a, b):
            rows = np.flatnonzero(within & (store.primitive[:n] == m))
            counts = store.step_return_count[rows]
            sides.append((store.scaled(store.s[rows]), store.step_return_sum[rows] / counts, counts))
        return fit_tie(sides[0], sides[1], self.value_split_p)

    @staticmethod
    def _due(key: tuple[int, int], support: int, checked: dict[tuple[int, int], int]) -> bool:
        """Whether a (state, primitive) is to be examined: never before, or with at least 1.5 times
        the support it had then (it is then recorded as examined at this support)."""
        if support < 1.5 * checked.get(key, 0):
            return False
        checked[key] = support
        return True

    def _halves_seeded_by(self, state: int, rows: np.ndarray, first: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """2-means of a state's data seeded at the centroids of `rows[first]` and `rows[~first]`
        (policy B: goal-leading data; the value split: high returns); None if either is empty or a
        half would be too small."""
        if first.all() or not first.any():
            return None
        scaled = self.store.scaled(self.store.s[rows])
        seeds = np.stack([scaled[first].mean(axis=0), scaled[~first].mean(axis=0)])
        return self._two_means(self.members(state), seeds=seeds)

    def _keep_split(self, state: int, halves: tuple[np.ndarray, np.ndarray], policy: str, split_states: set[int],
                    cut: AxisCut | None = None) -> Split:
        """Give the second half to a new state (beyond `cut`, if the halves are its sides); both
        are refitted at the next `resegment`."""
        child = self._apply_split(state, halves[1], cut)
        split_states.add(state)
        self._dirty.update((state, child))
        return Split(state, child, policy)

    def _two_means(self, members: np.ndarray, seeds: np.ndarray | None) -> tuple[np.ndarray, np.ndarray] | None:
        """2-means of the members' sensor outputs in the weighted norm; None if a half is too small."""
        if self.n_states >= self.max_states or len(members) < 2 * self.min_region_data:
            return None
        points = self.store.scaled(self.store.s[members])
        if seeds is None:
            _, assignment = kmeans2(points, 2, minit="++", seed=self.rng)
        else:
            _, assignment = kmeans2(points, seeds, minit="matrix", seed=self.rng)
        return self._halves_if_large(members[assignment == 0], members[assignment == 1])

    def _halves_if_large(self, first: np.ndarray, second: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """The two halves of a split, or None if either would hold fewer than `min_region_data` data."""
        if min(len(first), len(second)) < self.min_region_data:
            return None
        return first, second

    def _apply_split(self, state: int, moved: np.ndarray, cut: AxisCut | None = None) -> int:
        """Give the `moved` data of a state to a new state; return the new state's id.

        The new state keeps the state's cut sides; a motion split's `cut` adds its side below the
        threshold to the state's and the side beyond it (where `moved` are) to the new state's.
        """
        child = self.n_states
        self.n_states += 1
        self.labels[moved] = child
        sides = self._sides[state]
        self._sides_flat = None
        if cut is None:
            self._sides.append(sides)
        else:
            below, beyond = cut.sides()
            self._sides[state] = (*sides, below)
            self._sides.append((*sides, beyond))
        counts = np.zeros((1, self.store.n_primitives), dtype=np.int64)
        np.add.at(counts[0], self.store.primitive[moved], 1)
        self._model_data = np.vstack([self._model_data, counts])
        self._model_data[state] -= counts[0]
        for key in [k for k in self._models if k[0] == state]:
            del self._models[key]
        self._centroids.pop(state, None)
        return child

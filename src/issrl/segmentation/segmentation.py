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
  between the halves) and the motion split (a sensor output's motion reverses or a primitive's
  motion of it stops across a threshold, `issrl.segmentation.motion`).

Re-segmentation is incremental: a new datum whose gradient its region's model mispredicts by more
than `prediction_threshold` (or a region whose primitive has gathered enough data for a first or a
refreshed model) marks only that region for refitting; `resegment()` then refits and splits the
marked regions. A split never produces a region with fewer than `min_region_data` data, so
splitting settles once every region is either consistent or too small to divide.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import os

import numpy as np
from scipy import stats
from scipy.cluster.vq import kmeans2
from scipy.spatial import cKDTree

from issrl.segmentation.datastore import DataStore
from issrl.segmentation.halves import goal_shares_differ, returns_differ
from issrl.segmentation.local_model import LocalModel, fit_local_model
from issrl.segmentation.motion import AxisCut, CutSide, best_motion_cut
from issrl.segmentation.nearest import IncrementalNearest

__all__ = ["SPLIT_POLICIES", "Segmentation", "Split"]

_TIE_NEED = int(os.environ.get("TIE_NEED", "3"))
"""PROBE (tie split): a pair of primitives is tested once each has TIE_NEED x (dim + 1) step
returns in the state (data, or visits with TIE_VISITS=1)."""
_TIE_VISITS = bool(os.environ.get("TIE_VISITS"))
_TIE_BIND = bool(os.environ.get("TIE_BIND"))
"""PROBE: the tie binds as a cut side along its direction (an extra axis of the side table)."""
_TIE_REVERSE = bool(os.environ.get("TIE_REVERSE"))
"""PROBE: keep a tie only where the two primitives' mean step returns on each side favour the one
its lines favour there (the cut changes the better primitive, U-Tree's question)."""
_TIE_GATE = os.environ.get("TIE_GATE")
"""PROBE: the tie split runs first, and the value and motion splits hold back in a state until two
of its primitives have the tie's need (TIE_GATE=first: only until the first tie is made; root:
only the one first state, until a tie is first fitted)."""
_TIE_PARALLEL = float(os.environ["TIE_PARALLEL"]) if "TIE_PARALLEL" in os.environ else None
"""PROBE: no tie whose direction's |cos| with an earlier tie's exceeds this (the MountainCar ladder)."""
_TIE_GLOBAL = bool(os.environ.get("TIE_GLOBAL"))
"""PROBE: the tie is fitted over the whole record and cuts every state it crosses."""
_TIE_ROUNDOFF = bool(os.environ.get("TIE_ROUNDOFF"))
"""PROBE: no tie where the returns differ only by round-off (a task's truncated trials of a constant
reward give every step the same return, whose F-test otherwise reads the rounding)."""
_EVEN_HALVES = bool(os.environ.get("ISS_EVEN_HALVES"))
_EVEN_TIME = os.environ.get("ISS_EVEN_HALVES") == "time"
"""PROBE: ISS_EVEN_HALVES=time seeds those halves by the data's mean control step in their trials
(early and late), the guess at what F52's accidental cuts follow."""
"""PROBE: where one primitive's returns in a state are equal but for rounding, the value split
halves the state by 2-means (a deliberate cut without evidence, in place of F52's accident)."""
_TIE_P = float(os.environ["TIE_P"]) if "TIE_P" in os.environ else None
"""PROBE: the tie's F-test level (unset: value_split_p)."""

SPLIT_POLICIES = ("prediction", "reward", "value", "motion", "tie")
"""The paper's two split policies, A (prediction) and B (reward), and, beyond the paper, "value"
(V, after U-Tree: the returns that followed one primitive differ between the halves; it needs the
returns recorded per datum, `DataStore.record_return`) and "motion" (M: a sensor output moves one
way on one side of a threshold and the other way on the other, or a primitive moves it on one
side and not on the other, `issrl.segmentation.motion`)."""


@dataclass(frozen=True)
class Split:
    """One re-segmentation step: `parent` kept some of its data, `child` is the new state."""

    parent: int
    child: int
    policy: str  # "A" (prediction), "B" (reward), "V" (value) or "M" (motion)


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
            "reward" (B), the paper's two, and "value" and "motion" beyond it. Without
            "prediction" a misfit no longer splits a state; the local models are still fitted if
            `fit_models`.
        value_split_p: the value split (policy "value") keeps a split when a two-sample
            Kolmogorov-Smirnov test on the halves' mean returns per datum (one primitive) gives a
            p-value at most this (McCallum's U-Tree test, on the halves of 2-means).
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
        """PROBE (TIE_BIND): unit directions in scaled coordinates; side axis dim + k is the
        projection on row k."""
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
        """Scaled coordinates followed by their projections on the tie directions (PROBE)."""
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
        """The sides of the motion cuts that bind a state: its own and its ancestors' (`classify`)."""
        return self._sides[state]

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
        if len(self._tie_axes):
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
        self._tie_axes = np.asarray(arrays.get("tie_axes", np.zeros((0, store.dim))), dtype=np.float64).reshape(-1, store.dim)
        self._dirty = {int(k) for k in values["dirty"]}
        self._sides = [tuple(CutSide(int(axis), float(threshold), bool(beyond)) for axis, threshold, beyond in sides)
                       for sides in saved_sides]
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
        (the value split, beyond the paper; after McCallum's U-Tree).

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
            if _EVEN_HALVES and np.ptp(mean_return) <= 1e-9 * (1.0 + float(np.abs(mean_return).max())):
                if _EVEN_TIME:
                    timed = store.step_return_count[rows] > 0
                    place = np.where(timed, store.step_return_sum[rows] / np.maximum(store.step_return_count[rows], 1), 0.0)
                    if timed.sum() < 2 * self.min_outcome_support:
                        continue
                    later = place > np.median(place[timed])
                    halves = self._halves_seeded_by(state, rows[timed], later[timed])
                    if halves is None:
                        continue
                    in_second = np.isin(rows[timed], halves[1])
                    if min(in_second.sum(), (~in_second).sum()) < self.min_outcome_support:
                        continue
                    splits.append(self._keep_split(state, halves, "V", split_states))
                    continue
                halves = self._two_means(self.members(state), None)
                if halves is not None:
                    splits.append(self._keep_split(state, halves, "V", split_states))
                continue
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
        """PROBE (tie split): split a state where two primitives' fitted returns tie.

        For each state not in `skip` and each pair of primitives with the need in step returns,
        a weighted least-squares line of each primitive's mean step return per datum on the
        scaled sensor output; the state's data are divided by the sign of the lines' difference,
        kept if an F-test finds the slopes differ (against one slope shared by both, separate
        levels) and both sides keep `min_region_data`. The pair of smallest p is taken.
        """
        splits: list[Split] = []
        store = self.store
        n, dim, n_primitives = store.n, store.dim, store.n_primitives
        if "tie" not in self.split_by or n == 0:
            return splits
        level = self.value_split_p if _TIE_P is None else _TIE_P
        need = _TIE_NEED * (dim + 1)
        counts = store.step_return_count[:n]
        labels, primitives = self.labels[:n], store.primitive[:n]
        size = self.n_states * n_primitives
        pair = labels * n_primitives + primitives
        has = counts > 0
        support = np.bincount(pair[has], weights=counts[has] if _TIE_VISITS else None, minlength=size)
        support = support.reshape(self.n_states, n_primitives)
        split_states = set(skip)
        if _TIE_GLOBAL:
            return self._global_tie(support.sum(axis=0), need, level, split_states)
        for state in range(self.n_states):
            if state in split_states or self.n_states >= self.max_states:
                continue
            ready = np.flatnonzero(support[state] >= need)
            if len(ready) < 2:
                continue
            best: tuple[float, np.ndarray, float, int, int] | None = None
            for i, a in enumerate(ready):
                for b in ready[i + 1:]:
                    key = (state, int(a) * n_primitives + int(b))
                    if not self._due(key, int(min(support[state, a], support[state, b])), self._tie_checked):
                        continue
                    found = self._tie_fit(state, int(a), int(b))
                    if found is not None and found[0] <= level and (best is None or found[0] < best[0]):
                        best = (*found, int(a), int(b))
            if best is None:
                continue
            _, direction, offset, a, b = best
            members = self.members(state)
            points = store.scaled(store.s[members])
            beyond = points @ direction + offset > 0
            if _TIE_REVERSE and not self._tie_reverses(members, beyond, a, b):
                continue
            if _TIE_PARALLEL is not None and len(self._tie_axes) and np.max(
                np.abs(self._tie_axes @ direction)) > _TIE_PARALLEL * float(np.linalg.norm(direction)):
                continue
            halves = self._halves_if_large(members[~beyond], members[beyond])
            if halves is None:
                continue
            cut = None
            if _TIE_BIND:
                length = float(np.linalg.norm(direction))
                self._tie_axes = np.vstack([self._tie_axes, direction / length])
                cut = AxisCut(dim + len(self._tie_axes) - 1, -offset / length, 1.0)
            splits.append(self._keep_split(state, halves, "T", split_states, cut))
        return splits

    def _global_tie(self, support: np.ndarray, need: float, level: float, split_states: set[int]) -> list[Split]:
        """PROBE (TIE_GLOBAL): the tie fitted over the whole record, pair by pair; the best new one
        (no |cos| above 0.9 with a bound tie) cuts every state with data on both of its sides."""
        store = self.store
        n_primitives, dim = store.n_primitives, store.dim
        ready = np.flatnonzero(support >= need)
        best: tuple[float, np.ndarray, float] | None = None
        for i, a in enumerate(ready):
            for b in ready[i + 1:]:
                key = (-1, int(a) * n_primitives + int(b))
                if not self._due(key, int(min(support[a], support[b])), self._tie_checked):
                    continue
                found = self._tie_fit(None, int(a), int(b))
                if found is None or found[0] > level or (best is not None and found[0] >= best[0]):
                    continue
                length = float(np.linalg.norm(found[1]))
                if len(self._tie_axes) and np.max(np.abs(self._tie_axes @ found[1])) > 0.9 * length:
                    continue
                best = found
        splits: list[Split] = []
        if best is None:
            return splits
        _, direction, offset = best
        length = float(np.linalg.norm(direction))
        axis = direction / length
        made = False
        for state in range(self.n_states):
            if state in split_states or self.n_states >= self.max_states:
                continue
            members = self.members(state)
            if not len(members):
                continue
            beyond = store.scaled(store.s[members]) @ direction + offset > 0
            if beyond.all() or not beyond.any():
                continue
            halves = members[~beyond], members[beyond]
            if not made:
                self._tie_axes = np.vstack([self._tie_axes, axis])
                made = True
            cut = AxisCut(dim + len(self._tie_axes) - 1, -offset / length, 1.0)
            splits.append(self._keep_split(state, halves, "T", split_states, cut))
        return splits

    def tie_tested(self) -> bool:
        """PROBE (TIE_GATE=root): whether any tie has been fitted yet."""
        return bool(self._tie_checked)

    def ties_made(self) -> int:
        """PROBE (TIE_GATE=first): how many tie cuts are bound."""
        return len(self._tie_axes)

    def tie_unready(self) -> set[int]:
        """PROBE (TIE_GATE): the states in which fewer than two primitives have the tie's need."""
        store = self.store
        n = store.n
        need = _TIE_NEED * (store.dim + 1)
        counts = store.step_return_count[:n]
        pair = self.labels[:n] * store.n_primitives + store.primitive[:n]
        has = counts > 0
        support = np.bincount(pair[has], weights=counts[has] if _TIE_VISITS else None,
                              minlength=self.n_states * store.n_primitives).reshape(self.n_states, store.n_primitives)
        return {int(s) for s in np.flatnonzero((support >= need).sum(axis=1) < 2)}

    def _tie_reverses(self, members: np.ndarray, beyond: np.ndarray, a: int, b: int) -> bool:
        """Whether a's mean step return exceeds b's beyond the tie (where a's line is above) and
        falls below it on the other side, each mean weighted by visits."""
        store = self.store
        counts = store.step_return_count[members]
        sums = store.step_return_sum[members]
        primitives = store.primitive[members]
        gaps = []
        for side in (beyond, ~beyond):
            means = []
            for m in (a, b):
                rows = side & (primitives == m) & (counts > 0)
                if not rows.any():
                    return False
                means.append(sums[rows].sum() / counts[rows].sum())
            gaps.append(means[0] - means[1])
        return gaps[0] > 0 > gaps[1]

    def _tie_fit(self, state: int | None, a: int, b: int) -> tuple[float, np.ndarray, float] | None:
        """The F-test's p, and the difference of primitive a's and b's fitted lines (slope, level),
        over the state's data (state None: over every datum, TIE_GLOBAL)."""
        store = self.store
        n = store.n
        rows_of = {}
        within = np.ones(n, dtype=bool) if state is None else self.labels[:n] == state
        for m in (a, b):
            rows_of[m] = np.flatnonzero(within & (store.primitive[:n] == m) & (store.step_return_count[:n] > 0))
        dim = store.dim
        fits, rss_full = [], 0.0
        xs, ys, ws = [], [], []
        for m in (a, b):
            rows = rows_of[m]
            x = store.scaled(store.s[rows])
            y = store.step_return_sum[rows] / store.step_return_count[rows]
            w = np.sqrt(store.step_return_count[rows].astype(np.float64))
            design = np.column_stack([x, np.ones(len(rows))])
            coef, *_ = np.linalg.lstsq(design * w[:, None], y * w, rcond=None)
            rss_full += float(np.sum(((design @ coef - y) * w) ** 2))
            fits.append(coef)
            xs.append(x), ys.append(y), ws.append(w)
        n_rows = sum(len(y) for y in ys)
        dof = n_rows - 2 * (dim + 1)
        if dof <= 0:
            return None
        shared = np.vstack([np.column_stack([xs[0], np.ones(len(ys[0])), np.zeros(len(ys[0]))]),
                            np.column_stack([xs[1], np.zeros(len(ys[1])), np.ones(len(ys[1]))])])
        y, w = np.concatenate(ys), np.concatenate(ws)
        if _TIE_ROUNDOFF and np.ptp(y) <= 1e-9 * (1.0 + float(np.abs(y).max())):
            return None
        coef, *_ = np.linalg.lstsq(shared * w[:, None], y * w, rcond=None)
        rss_shared = float(np.sum(((shared @ coef - y) * w) ** 2))
        if rss_full <= 0.0:
            return None
        f_value = max(rss_shared - rss_full, 0.0) / dim / (rss_full / dof)
        p = float(stats.f.sf(f_value, dim, dof))
        difference = fits[0] - fits[1]
        if not np.any(difference[:dim]):
            return None
        return p, difference[:dim], float(difference[dim])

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

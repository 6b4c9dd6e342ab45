"""Fitted Q iteration with extremely randomised trees: the batch-mode peer of the comparison.

Ernst, Geurts & Wehenkel, "Tree-based batch mode reinforcement learning", JMLR 6 (2005), section
3: from a set of transitions (s, a, r, s', terminal), Q_0 = 0 and, for k = 1, 2, ..., Q_k is the
regression of r + gamma max_a' Q_{k-1}(s', a') (r alone after a termination) on (s, a). The
regressor is theirs, extremely randomised trees (scikit-learn's `ExtraTreesRegressor`, every input
tried at each split, their K = n), one model over the features and the primitive's one-hot code.
Regression trees partition the sensor space where the values differ, and every stored transition
is reused at every refit: the well-known relative of a self-segmenting learner.

Online here, trial by trial like every other agent: each control step's transition goes into a
ring buffer of `capacity` (the oldest is overwritten); after every `refit_every` trials,
`iterations` more iterations run over the buffer, continuing from the last refit's model, so the
sweeps add up over refits (a 30 Hz task needs hundreds for a goal's value to reach the start);
between refits the primitives are epsilon-greedy in the current model (uniformly random before
the first).

The defaults (a refit every 10 trials of 10 iterations, 10 trees with leaves of 5 or more, 50,000
transitions) were the best of six settings tried on the soccer task's `easy` starts
(docs/research-log.md, "Fitted Q iteration"): what counts is the number of iterations in all and
the data kept.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from sklearn.ensemble import ExtraTreesRegressor

from issrl.trials import TrialLearner, TrialOutcome, check_success_rule, epsilon_greedy, greedy, is_success

__all__ = ["FittedQAgent", "Forest", "Transitions", "fitted_q_iteration", "q_table"]


class Transitions(NamedTuple):
    """A batch of transitions: states (n, d), primitives (n,), rewards (n,), next states (n, d),
    and whether each ended the trial by termination (no bootstrap after it)."""

    s: np.ndarray
    a: np.ndarray
    r: np.ndarray
    s_next: np.ndarray
    terminal: np.ndarray


class Forest:
    """The fitted trees of a regression forest, predicting as the forest does (the mean of its
    trees, summed in order: the same floats as `ExtraTreesRegressor.predict`), kept as plain data.

    Each tree is scikit-learn's own structure (`estimator.tree_`); `arrays` and `from_arrays`
    carry it as the node table and leaf values that scikit-learn's own persistence
    (`Tree.__getstate__`) consists of, so a checkpoint needs no pickle.
    """

    def __init__(self, trees: list[Any]) -> None:
        if not trees:
            raise ValueError("a forest needs at least one tree")
        self.trees = trees

    @classmethod
    def of(cls, regressor: Any) -> Forest:
        """The trees of a fitted forest regressor (`estimators_`)."""
        return cls([estimator.tree_ for estimator in regressor.estimators_])

    @property
    def node_count(self) -> int:
        return int(sum(tree.node_count for tree in self.trees))

    def predict(self, rows: np.ndarray) -> np.ndarray:
        """The mean prediction of the trees for float32 rows (n, inputs)."""
        rows = np.ascontiguousarray(rows, dtype=np.float32)
        return sum(tree.predict(rows)[:, 0] for tree in self.trees) / len(self.trees)

    def arrays(self) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """Each tree's node table and values, and the scalars that rebuild it."""
        arrays: dict[str, np.ndarray] = {}
        depths = []
        for i, tree in enumerate(self.trees):
            state = tree.__getstate__()
            arrays[f"tree{i}_nodes"], arrays[f"tree{i}_values"] = state["nodes"], state["values"]
            depths.append(int(state["max_depth"]))
        return arrays, {"n_inputs": int(self.trees[0].n_features), "max_depths": depths}

    @classmethod
    def from_arrays(cls, arrays: dict[str, np.ndarray], document: dict[str, Any]) -> Forest:
        from sklearn.tree._tree import Tree  # the structure `estimator.tree_` is, as unpickling builds it

        trees = []
        for i, depth in enumerate(document["max_depths"]):
            nodes, values = arrays[f"tree{i}_nodes"], arrays[f"tree{i}_values"]
            tree = Tree(int(document["n_inputs"]), np.ones(1, dtype=np.intp), 1)
            tree.__setstate__({"max_depth": int(depth), "node_count": len(nodes), "nodes": nodes, "values": values})
            trees.append(tree)
        return cls(trees)


def _inputs(s: np.ndarray, a: np.ndarray, n_actions: int) -> np.ndarray:
    """Regression inputs: the features beside the primitive's one-hot code."""
    return np.hstack([s, np.eye(n_actions)[a]]).astype(np.float32)


def q_table(model: ExtraTreesRegressor | Forest, s: np.ndarray, n_actions: int) -> np.ndarray:
    """Q(s, a) of every row of s (n, d) and every primitive a, as an (n, n_actions) array."""
    n = len(s)
    rows = _inputs(np.repeat(s, n_actions, axis=0), np.tile(np.arange(n_actions), n), n_actions)
    return model.predict(rows).reshape(n, n_actions)


def fitted_q_iteration(
    batch: Transitions,
    n_actions: int,
    gamma: float,
    iterations: int,
    new_regressor: Any,
    model: ExtraTreesRegressor | Forest | None = None,
) -> ExtraTreesRegressor | Forest | None:
    """`iterations` steps of fitted Q iteration over `batch` (Ernst et al. 2005, section 3).

    Args:
        batch: the transitions.
        n_actions: number of primitives.
        gamma: discount per transition.
        iterations: regressions to run.
        new_regressor: called with no argument, an unfitted regressor for each iteration.
        model: Q_{k-1} to continue from (None: Q_0 = 0).

    Returns:
        The last regression, Q_{k-1+iterations} (`model` itself when `iterations` is 0).
    """
    inputs = _inputs(batch.s, batch.a, n_actions)
    continuing = ~batch.terminal
    for _ in range(iterations):
        targets = batch.r.astype(np.float64)
        if model is not None:
            targets = targets + gamma * continuing * q_table(model, batch.s_next, n_actions).max(axis=1)
        model = new_regressor().fit(inputs, targets)
    return model


class FittedQAgent(TrialLearner):
    """Fitted Q iteration over extremely randomised trees, refitted between trials.

    Args:
        observation_space: a `Box`; its features are the regression's inputs as they are.
        action_space: the primitives, a `Discrete` space.
        seed: seed of exploration, of the trees and of each trial's reset.
        refit_every: trials between refits.
        iterations: fitted-Q iterations per refit, continuing from the last model.
        n_estimators, min_samples_leaf: the trees' settings (`ExtraTreesRegressor`).
        capacity: transitions kept (a ring buffer: the newest `capacity` control steps).
        gamma: discount per control step.
        epsilon: share of random primitives between refits.
        failure_reward: added to the reward of a step that ends the trial without the goal.
        success_when: what makes a trial a success (`issrl.trials.is_success`).
    """

    size_unit = "parameters"
    resumable = True

    def __init__(
        self,
        observation_space: gym.Space,
        action_space: gym.Space,
        seed: int = 0,
        refit_every: int = 10,
        iterations: int = 10,
        n_estimators: int = 10,
        min_samples_leaf: int = 5,
        capacity: int = 50_000,
        gamma: float = 0.99,
        epsilon: float = 0.1,
        failure_reward: float = 0.0,
        success_when: str = "positive_reward",
    ) -> None:
        if not isinstance(observation_space, spaces.Box) or len(observation_space.shape) != 1:
            raise TypeError(f"observation_space must be a one-dimensional gymnasium.spaces.Box, got {observation_space!r}")
        if not isinstance(action_space, spaces.Discrete):
            raise TypeError(f"action_space must be gymnasium.spaces.Discrete, got {action_space!r}")
        for name, value in (("refit_every", refit_every), ("iterations", iterations), ("n_estimators", n_estimators),
                            ("min_samples_leaf", min_samples_leaf), ("capacity", capacity)):
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise ValueError(f"{name}={value!r} must be a positive integer")
        for name, value in (("gamma", gamma), ("epsilon", epsilon)):
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"{name}={value!r} must lie in [0, 1]")
        self.observation_space = observation_space
        self.action_space = action_space
        self.seed = seed
        self.refit_every = refit_every
        self.iterations = iterations
        self.n_estimators = n_estimators
        self.min_samples_leaf = min_samples_leaf
        self.capacity = capacity
        self.gamma = gamma
        self.epsilon = epsilon
        self.failure_reward = failure_reward
        self.success_when = check_success_rule(success_when)
        self.n_actions = int(action_space.n)
        dim = observation_space.shape[0]
        self.rng_ = np.random.default_rng(seed)
        self.model_: Forest | None = None
        self.trials_done_ = 0
        self.refits_ = 0
        self._s = np.zeros((capacity, dim))
        self._a = np.zeros(capacity, dtype=np.int64)
        self._r = np.zeros(capacity)
        self._s_next = np.zeros((capacity, dim))
        self._terminal = np.zeros(capacity, dtype=bool)
        self._stored = 0
        # One query row per primitive: the features are written in at each step.
        self._query = _inputs(np.zeros((self.n_actions, dim)), np.arange(self.n_actions), self.n_actions)

    @property
    def size(self) -> int:
        """Learned parameters: the nodes of every tree (a threshold or a leaf value each)."""
        if self.model_ is None:
            return 0
        return self.model_.node_count

    @property
    def n_data(self) -> int:
        """Transitions held in the ring buffer."""
        return min(self._stored, self.capacity)

    def transitions(self) -> Transitions:
        """The stored transitions, oldest first."""
        n = self.n_data
        order = (np.arange(n) + self._stored) % self.capacity if self._stored > self.capacity else np.arange(n)
        return Transitions(self._s[order], self._a[order], self._r[order], self._s_next[order], self._terminal[order])

    def q_values(self, observation: Any) -> np.ndarray:
        """Q(s, a) of every primitive in the current model (zeros before the first refit)."""
        if self.model_ is None:
            return np.zeros(self.n_actions)
        self._query[:, : self._s.shape[1]] = np.asarray(observation, dtype=np.float32)
        # The trees one by one (`Forest`): the forest regressor's own predict costs about 2 ms a
        # call in job dispatch, run at every control step.
        return self.model_.predict(self._query)

    def act(self, observation: Any) -> int:
        """The greedy primitive of the current model (ties broken at random)."""
        return greedy(self.q_values(observation), self.rng_)

    def _new_regressor(self) -> ExtraTreesRegressor:
        return ExtraTreesRegressor(
            n_estimators=self.n_estimators, min_samples_leaf=self.min_samples_leaf, max_features=1.0,
            random_state=int(self.rng_.integers(2**31)),
        )

    def refit(self) -> None:
        """`iterations` more fitted-Q iterations over the stored transitions."""
        if self.n_data:
            self.model_ = Forest.of(fitted_q_iteration(
                self.transitions(), self.n_actions, self.gamma, self.iterations, self._new_regressor, self.model_
            ))
            self.refits_ += 1

    def learned_state(self) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """The stored transitions, the trees, the random generator and the counters."""
        arrays = {"s": self._s, "a": self._a, "r": self._r, "s_next": self._s_next, "terminal": self._terminal}
        document: dict[str, Any] = {
            "rng_state": self.rng_.bit_generator.state, "trials_done": self.trials_done_, "refits": self.refits_,
            "stored": self._stored, "forest": None,
        }
        if self.model_ is not None:
            forest_arrays, document["forest"] = self.model_.arrays()
            arrays.update(forest_arrays)
        return {name: np.array(array) for name, array in arrays.items()}, document

    def restore_learned_state(self, arrays: dict[str, np.ndarray], document: dict[str, Any]) -> None:
        if arrays["s"].shape != self._s.shape:
            raise ValueError(f"saved transitions of shape {arrays['s'].shape} do not fit this learner's {self._s.shape}")
        self._s, self._a, self._r = arrays["s"].copy(), arrays["a"].copy(), arrays["r"].copy()
        self._s_next, self._terminal = arrays["s_next"].copy(), arrays["terminal"].copy()
        self.model_ = None if document["forest"] is None else Forest.from_arrays(arrays, document["forest"])
        self.rng_.bit_generator.state = document["rng_state"]
        self.trials_done_, self.refits_ = int(document["trials_done"]), int(document["refits"])
        self._stored = int(document["stored"])

    def _store(self, s: np.ndarray, a: int, r: float, s_next: np.ndarray, terminal: bool) -> None:
        i = self._stored % self.capacity
        self._s[i], self._a[i], self._r[i], self._s_next[i], self._terminal[i] = s, a, r, s_next, terminal
        self._stored += 1

    def _run_trial(self, env: gym.Env, reset_seed: int, options: dict[str, Any] | None) -> TrialOutcome:
        observation, _ = env.reset(seed=reset_seed, options=options)
        s = np.asarray(observation, dtype=np.float64)
        steps, env_return = 0, 0.0
        while True:
            if self.model_ is None:
                action = int(self.rng_.integers(self.n_actions))
            else:
                action = epsilon_greedy(self.q_values(s), self.epsilon, self.rng_)
            observation, reward, terminated, truncated, _ = env.step(action)
            s_next = np.asarray(observation, dtype=np.float64)
            steps += 1
            env_return += float(reward)
            success = is_success(terminated, truncated, float(reward), env_return, self.success_when)
            r = float(reward) + (self.failure_reward if terminated and not success else 0.0)
            self._store(s, action, r, s_next, terminated)
            if terminated or truncated:
                break
            s = s_next
        if (self.trials_done_ + 1) % self.refit_every == 0:
            self.refit()
        return TrialOutcome(success, steps, env_return)

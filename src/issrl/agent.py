"""The learner: Q-learning over incrementally segmented states (Takahashi, Asada & Hosoda, 1996).

Sections 2-4 of the paper, for any Gymnasium task with a 1-D Box observation (the sensor space)
and a Discrete action space (the action primitives):

1. every control step's (primitive, sensor output, gradient) goes into the data store (4.1) and
   is checked against its region's local model; inconsistent regions are refitted and split
   (policy A, 4.2), and regions whose primitive led both to the goal and elsewhere are split by
   the reward (policy B, 4.2);
2. the regions are the states; an *action* is a sequence of primitives until the state changes
   (4.1, 4.3). In the "paper" action mode a state with every object in view offers its observed
   successor states as *target states*, driven to by eq. 2 with the region's local models, plus
   the primitives for exploration; where an object is lost the action is one primitive repeated.
   In the "primitive" mode every action is one primitive repeated;
3. Q-learning (eq. 1) per action, with the paper's rewards (+1 at the goal, -0.1 for any other
   action) and 10 % random actions (section 6);
4. after each re-segmentation the new states' Q values are the count-weighted mix of the old (eq. 3,
   4), for primitive and target-state actions alike.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from issrl.persistence import read_json, read_npz, write_json, write_npz
from issrl.replay import NO_PRIMITIVE, MacroMemory
from issrl.seeding import trial_seed
from issrl.segmentation.datastore import DataStore
from issrl.segmentation.segmentation import Segmentation, Split
from issrl.segmentation.transfer import count_matrix, transfer_q

__all__ = [
    "ISSAgent", "ISSConfig", "TrainingLog", "check_success_rule", "eq2_primitive", "is_success", "q_learning_update",
]

FORMAT = "issrl.ISSAgent/1"
"""Tag written into every saved model; a file without it is refused."""

MacroTransition = tuple[np.ndarray, int | None, np.ndarray | None, float, np.ndarray, bool, int]
"""One finished action: (start sensor output, primitive or None, target representative or None,
reward, end sensor output, terminated, control steps)."""

ACTION_MODES = ("paper", "primitive")
DISCOUNTS = ("per_action", "per_step")
REWARD_SOURCES = ("paper", "environment")
SUCCESS_RULES = ("positive_reward", "terminated")


@dataclass(frozen=True)
class ISSConfig:
    """Hyperparameters of `ISSAgent`.

    Every distance is in the weighted norm |x|_W = sqrt(sum_k (w_k x_k)^2) of section 4.1, and
    every gradient is per `dt_s` seconds, so thresholds are in weighted units.
    """

    action_mode: str = "paper"
    """"paper": target states where all objects are visible, primitives where one is lost (4.3);
    "primitive": every action is a primitive repeated until the state changes."""
    alpha: float = 0.25
    """Learning rate of eq. 1."""
    gamma: float = 0.9
    """Discount factor of eq. 1, per action (macro action) or per control step (see `discount`)."""
    discount: str = "per_action"
    """"per_action": gamma once per macro action, eq. 1 as written; "per_step" (beyond the paper,
    semi-Markov Q-learning): gamma to the power of the action's duration in control steps, so a
    long wait costs time (an action that only idles is no longer as good as one that scores soon)."""
    epsilon: float = 0.1
    """Share of random actions (section 6: 90 % greedy, 10 % random)."""
    goal_reward: float = 1.0
    """Reward of an action that reaches the goal (section 6)."""
    action_reward: float = -0.1
    """Reward of every other action (section 6)."""
    failure_reward: float | None = None
    """Reward of an action that ends the trial without the goal (the soccer task: ball out of
    play). None: `action_reward`, the paper's "otherwise" (which makes failing cheaper than
    going on); a value well below the return of going on makes failure unattractive."""
    reward_source: str = "paper"
    """"paper": goal_reward / action_reward per action; "environment": the sum of the task's
    own rewards over the action's steps."""
    success_when: str = "positive_reward"
    """What counts as reaching the goal: "positive_reward" (a terminating step paid > 0, the
    soccer task's goal) or "terminated" (any termination, e.g. MountainCar)."""
    initial_q: float = 0.0
    """Q of actions never tried, and of states that hold no data after a split."""
    eps: float = 0.15
    """Similarity threshold of the merge rule (4.1)."""
    beta: float = 0.7
    """Share of the stored gradient kept on a merge (4.1): sdot_i <- (1 - beta) sdot_j + beta sdot_i."""
    max_data: int = 100_000
    """Hard bound on stored data; beyond it every observation merges into its nearest datum."""
    feature_weights: tuple[float, ...] | None = None
    """Weights of the norm; None: 1 / (high - low) of the observation space's bounds."""
    dt_s: float = 1.0
    """Time step of the gradient, sdot = (s' - s) / dt_s (1: per control step)."""
    variance_threshold: float = 1e-3
    """Policy A: a region splits while some primitive's unbiased residual variance exceeds this."""
    prediction_factor: float = 9.0
    """A datum whose squared prediction error exceeds prediction_factor x variance_threshold
    triggers a refit of its region."""
    min_model_data: int | None = None
    """Data of one primitive in one region needed for its local model; None: 2 (dim + 1). It is
    never below dim + 2, where the unbiased residual variance first exists."""
    min_region_data: int = 24
    """No split leaves a region with fewer data: splitting settles."""
    min_outcome_support: int = 3
    """Policy B needs this many goal and this many non-goal outcomes of one primitive in a region."""
    min_goal_share_gap: float = 0.3
    """Policy B keeps a split only if the halves' goal shares differ by at least this much."""
    max_states: int = 300
    """The partition never grows past this many states."""
    max_macro_steps: int = 60
    """An action that has not changed the state after this many steps ends (4.1)."""
    target_horizon_s: float = 1.0
    """Eq. 2's desired gradient is (s_d - s) / target_horizon_s; 1 is the paper's literal form."""
    lost_position_features: tuple[int, ...] = ()
    """Features that read +-L when their object is lost (the soccer task: (0, 2))."""
    lost_position_threshold: float = 1.5
    """A feature listed above with |value| >= this marks its object as lost."""
    replay_backward: bool = False
    """Beyond the paper (DESIGN 9): after each trial, apply eq. 1 again to the trial's macro
    transitions from the last to the first, so a goal's value reaches the trial's start at once
    (Lin's backward experience replay). False: the paper's one update per action."""
    replay_memory: int = 0
    """Beyond the paper (DESIGN 9): macro transitions remembered for Dyna-style replay (0: none)."""
    replay_samples: int = 0
    """Remembered transitions replayed through eq. 1 after each trial, drawn at random."""

    def __post_init__(self) -> None:
        _check_choice("action_mode", self.action_mode, ACTION_MODES)
        _check_choice("discount", self.discount, DISCOUNTS)
        _check_choice("reward_source", self.reward_source, REWARD_SOURCES)
        _check_choice("success_when", self.success_when, SUCCESS_RULES)
        for name in ("alpha", "gamma", "epsilon"):
            _check_range(name, getattr(self, name), 0.0, 1.0)
        _check_range("beta", self.beta, 0.0, 1.0, open_ends=True)
        for name in ("eps", "dt_s", "variance_threshold", "prediction_factor", "target_horizon_s"):
            if not (math.isfinite(getattr(self, name)) and getattr(self, name) > 0):
                raise ValueError(f"{name}={getattr(self, name)!r} must be a positive finite number")
        if self.failure_reward is not None and not math.isfinite(self.failure_reward):
            raise ValueError(f"failure_reward={self.failure_reward!r} must be finite or None")
        if self.min_model_data is not None and (not isinstance(self.min_model_data, int) or self.min_model_data < 1):
            raise ValueError(f"min_model_data={self.min_model_data!r} must be a positive integer or None")
        for name in ("max_data", "min_region_data", "min_outcome_support", "max_states", "max_macro_steps"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise ValueError(f"{name}={value!r} must be a positive integer")
        for name in ("replay_memory", "replay_samples"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 0:
                raise ValueError(f"{name}={value!r} must be a non-negative integer")
        if self.replay_samples and not self.replay_memory:
            raise ValueError(f"replay_samples={self.replay_samples} needs replay_memory > 0 to draw from")
        if not isinstance(self.replay_backward, bool):
            raise ValueError(f"replay_backward={self.replay_backward!r} must be true or false")
        for name in ("goal_reward", "action_reward", "initial_q", "lost_position_threshold", "min_goal_share_gap"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"{name}={getattr(self, name)!r} must be finite")
        if self.feature_weights is not None:
            weights = np.asarray(self.feature_weights, dtype=np.float64)
            if weights.ndim != 1 or not np.all(np.isfinite(weights)) or np.any(weights <= 0):
                raise ValueError(f"feature_weights={self.feature_weights!r} must be positive finite numbers")
            object.__setattr__(self, "feature_weights", tuple(float(w) for w in weights))
        object.__setattr__(self, "lost_position_features", tuple(int(k) for k in self.lost_position_features))

    @classmethod
    def from_dict(cls, values: dict[str, Any]) -> ISSConfig:
        """Build from a mapping, refusing unknown names with the list of known ones."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise ValueError(f"unknown hyperparameter(s) {unknown}; known: {sorted(known)}")
        values = dict(values)
        for name in ("feature_weights", "lost_position_features"):
            if isinstance(values.get(name), list):
                values[name] = tuple(values[name])
        return cls(**values)


@dataclass
class TrainingLog:
    """One row per trial: what `ISSAgent.train` returns."""

    trial: list[int] = field(default_factory=list)
    success: list[bool] = field(default_factory=list)
    steps: list[int] = field(default_factory=list)
    env_return: list[float] = field(default_factory=list)
    n_states: list[int] = field(default_factory=list)
    n_data: list[int] = field(default_factory=list)
    wall_time_s: list[float] = field(default_factory=list)

    def __len__(self) -> int:
        return len(self.trial)

    def append(self, row: dict[str, Any]) -> None:
        """Add one trial's row (a value for every column)."""
        for name in self.__dataclass_fields__:
            getattr(self, name).append(row[name])

    def rows(self) -> list[dict[str, Any]]:
        """The log as a list of dicts (one per trial), e.g. for a CSV writer."""
        columns = asdict(self)
        return [{name: columns[name][i] for name in columns} for i in range(len(self))]


@dataclass
class _Macro:
    """The action being executed: a primitive repeated, or a target state driven to by eq. 2."""

    state: int
    action: int
    start: np.ndarray
    target: np.ndarray | None
    models: tuple[np.ndarray, np.ndarray, np.ndarray] | None
    steps: int = 0
    env_reward: float = 0.0
    data: list[int] = field(default_factory=list)


class ISSAgent:
    """Incremental state space segmentation with Q-learning (the paper's method).

    Args:
        observation_space: a 1-D `Box` (the sensor space).
        action_space: a `Discrete` space (the action primitives).
        seed: seed of the agent's one random generator (and of each trial's environment reset).
        **hyperparameters: fields of `ISSConfig`.

    Learned state (set by `train`): `store_` (data, 4.1), `segmentation_` (states, 4.2), `q_`
    (action values: columns 0..n_primitives-1 are primitives, column n_primitives + j is the
    target state j), `targets_` (which target states each state offers), `trials_done_`, and
    `memory_` (remembered macro transitions, only with `replay_memory`).
    """

    def __init__(self, observation_space: gym.Space, action_space: gym.Space, seed: int = 0, **hyperparameters: Any) -> None:
        if not isinstance(observation_space, spaces.Box) or len(observation_space.shape) != 1:
            raise TypeError(f"observation_space must be a 1-D gymnasium.spaces.Box, got {observation_space!r}")
        if not isinstance(action_space, spaces.Discrete):
            raise TypeError(f"action_space must be gymnasium.spaces.Discrete, got {action_space!r}")
        if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
            raise ValueError(f"seed={seed!r} must be a non-negative integer")
        self.observation_space = observation_space
        self.action_space = action_space
        self.seed = seed
        self.config = ISSConfig.from_dict(hyperparameters)
        dim = observation_space.shape[0]
        if self.config.feature_weights is not None and len(self.config.feature_weights) != dim:
            raise ValueError(f"feature_weights has {len(self.config.feature_weights)} entries, the observation {dim}")
        for k in self.config.lost_position_features:
            if not 0 <= k < dim:
                raise ValueError(f"lost_position_features entry {k} is outside the observation's {dim} features")

    # ------------------------------------------------------------------ set-up
    @property
    def n_primitives(self) -> int:
        return int(self.action_space.n)

    def _weights(self) -> np.ndarray:
        if self.config.feature_weights is not None:
            return np.asarray(self.config.feature_weights)
        span = (self.observation_space.high - self.observation_space.low).astype(np.float64)
        if not np.all(np.isfinite(span)) or np.any(span <= 0):
            raise ValueError(
                f"the observation space's bounds {self.observation_space} do not give finite ranges; "
                "pass feature_weights=(1 / typical range of each feature, ...)"
            )
        return 1.0 / span

    def _initialise(self) -> None:
        cfg = self.config
        self.rng_ = np.random.default_rng(self.seed)
        self.store_ = DataStore(self._weights(), self.n_primitives, cfg.eps, cfg.beta, cfg.max_data)
        self.segmentation_ = self._new_segmentation(self.store_)
        self.q_ = np.full((1, self.n_primitives + 1), cfg.initial_q)
        self.targets_ = np.zeros((1, 1), dtype=bool)
        self.trials_done_ = 0
        self.memory_ = MacroMemory(cfg.replay_memory, self.store_.dim) if cfg.replay_memory else None
        self._policy_macro: _Macro | None = None

    def _new_segmentation(self, store: DataStore) -> Segmentation:
        cfg = self.config
        return Segmentation(
            store,
            variance_threshold=cfg.variance_threshold,
            prediction_threshold=cfg.prediction_factor * cfg.variance_threshold,
            min_model_data=cfg.min_model_data or 2 * (store.dim + 1),
            min_region_data=cfg.min_region_data,
            min_outcome_support=cfg.min_outcome_support,
            min_goal_share_gap=cfg.min_goal_share_gap,
            max_states=cfg.max_states,
            rng=self.rng_,
        )

    def _require_fitted(self) -> None:
        if not hasattr(self, "q_"):
            raise RuntimeError("this ISSAgent has not been trained yet: call train(env, trials) first")

    # ------------------------------------------------------------------ queries
    @property
    def n_states(self) -> int:
        self._require_fitted()
        return self.segmentation_.n_states

    @property
    def n_data(self) -> int:
        self._require_fitted()
        return self.store_.n

    def classify(self, observation: Any) -> int:
        """The state of an observation (NN over the stored representatives, 4.2)."""
        self._require_fitted()
        return self.segmentation_.classify(self._check_observation(observation))

    def _check_observation(self, observation: Any) -> np.ndarray:
        s = np.asarray(observation, dtype=np.float64)
        if s.shape != self.observation_space.shape:
            raise ValueError(f"observation has shape {s.shape}, expected {self.observation_space.shape}: {observation!r}")
        if not np.all(np.isfinite(s)):
            raise ValueError(f"observation contains NaN or infinity: {observation!r}")
        return s

    def _lost(self, s: np.ndarray) -> tuple[bool, ...]:
        threshold = self.config.lost_position_threshold
        return tuple(bool(abs(s[k]) >= threshold) for k in self.config.lost_position_features)

    # ------------------------------------------------------------------ action selection
    def _available(self, state: int, s: np.ndarray) -> np.ndarray:
        """Action columns offered in a state: the primitives, and its targets where all is in view."""
        columns = np.arange(self.n_primitives)
        if self.config.action_mode == "paper" and not any(self._lost(s)):
            columns = np.concatenate([columns, self.n_primitives + np.flatnonzero(self.targets_[state])])
        return columns

    def _choose(self, state: int, s: np.ndarray, explore: bool) -> _Macro:
        """Epsilon-greedy over the available actions (ties broken at random)."""
        columns = self._available(state, s)
        if explore and self.rng_.random() < self.config.epsilon:
            action = int(columns[self.rng_.integers(len(columns))])
        else:
            values = self.q_[state, columns]
            best = columns[values == values.max()]
            action = int(best[self.rng_.integers(len(best))]) if len(best) > 1 else int(best[0])
        if action < self.n_primitives:
            return _Macro(state, action, s, None, None)
        target = action - self.n_primitives
        return _Macro(state, action, s, self.segmentation_.representative(target).copy(), self._stacked_models(state))

    def _stacked_models(self, state: int) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """(primitives, A stack, b stack) of the state's fitted local models, for eq. 2."""
        found = [(m, model) for m in range(self.n_primitives) if (model := self.segmentation_.model(state, m)) is not None]
        if not found:
            return None
        return (
            np.array([m for m, _ in found]),
            np.stack([model.coef for _, model in found]),
            np.stack([model.intercept for _, model in found]),
        )

    def _primitive(self, macro: _Macro, s: np.ndarray) -> int:
        """The primitive to execute now: the macro's own, or eq. 2 toward its target state."""
        if macro.target is None:
            return macro.action
        if macro.models is None:
            return int(self.rng_.integers(self.n_primitives))
        primitives, coef, intercept = macro.models
        return eq2_primitive(macro.target, s, primitives, coef, intercept, self.store_.weights, self.config.target_horizon_s)

    # ------------------------------------------------------------------ learning
    def _q_update(
        self, state: int, action: int, reward: float, next_state: int, s_next: np.ndarray, terminal: bool, steps: int
    ) -> None:
        """Eq. 1 for a macro action of `steps` control steps that ended in `next_state` (no
        bootstrap after a termination)."""
        cfg = self.config
        next_value = float(self.q_[next_state, self._available(next_state, s_next)].max())
        gamma = cfg.gamma**steps if cfg.discount == "per_step" else cfg.gamma
        q = self.q_[state, action]
        self.q_[state, action] = q_learning_update(q, reward, next_value, cfg.alpha, gamma, terminal)

    def _replay(self, transitions: list[MacroTransition]) -> None:
        """Eq. 1 again for remembered macro transitions, classified with the current states.

        A target-state action counts as the target its representative now falls in, and is
        skipped where that state is not (or no longer) offered as a target (DESIGN 9).
        """
        for start, primitive, target, reward, end, terminal, steps in transitions:
            state = self.segmentation_.classify(start)
            if primitive is not None:
                action = primitive
            else:
                target_state = self.segmentation_.classify(target)
                if not self.targets_[state, target_state]:
                    continue
                action = self.n_primitives + target_state
            self._q_update(state, action, reward, self.segmentation_.classify(end), end, terminal, steps)

    def _replay_after_trial(self, trial_transitions: list[MacroTransition]) -> None:
        """Beyond the paper (DESIGN 9): backward replay of the trial just ended, then remember its
        transitions and replay `replay_samples` remembered ones (by position, oldest first)."""
        cfg = self.config
        if cfg.replay_backward:
            self._replay(trial_transitions[::-1])
        if self.memory_ is None:
            return
        for transition in trial_transitions:
            self.memory_.append(*transition)
        if cfg.replay_samples:
            memory = self.memory_
            slots = memory.chronological_slots()[self.rng_.integers(len(memory), size=cfg.replay_samples)]
            self._replay(
                [
                    (
                        memory.start[k],
                        None if memory.primitive[k] == NO_PRIMITIVE else int(memory.primitive[k]),
                        memory.target[k] if memory.primitive[k] == NO_PRIMITIVE else None,
                        float(memory.reward[k]),
                        memory.end[k],
                        bool(memory.terminal[k]),
                        int(memory.steps[k]),
                    )
                    for k in slots
                ]
            )

    def _add_target(self, state: int, successor: int, action: int) -> None:
        """Offer `successor` as a target state of `state` (4.3), valued like the action that got there.

        A new target starts from the Q of the action that just reached it rather than from
        `initial_q`: with the paper's negative action reward, 0 would be optimistic and every newly
        seen successor would be tried before anything learned.
        """
        if not self.targets_[state, successor]:
            self.targets_[state, successor] = True
            self.q_[state, self.n_primitives + successor] = self.q_[state, action]

    def _grow_tables(self) -> None:
        n = self.segmentation_.n_states
        old = self.q_.shape[0]
        if n == old:
            return
        q = np.full((n, self.n_primitives + n), self.config.initial_q)
        q[:old, : self.n_primitives + old] = self.q_
        targets = np.zeros((n, n), dtype=bool)
        targets[:old, :old] = self.targets_
        self.q_, self.targets_ = q, targets

    def _transfer(self, old_labels: np.ndarray, n_old: int) -> None:
        """Eq. 3-4 after a re-segmentation: new Q rows and target columns mix the old ones."""
        self._grow_tables()
        n_new = self.segmentation_.n_states
        t = count_matrix(old_labels, self.segmentation_.labels[: self.store_.n], n_old, n_new)
        p, default = self.n_primitives, self.config.initial_q
        rows = transfer_q(self.q_[:n_old, : p + n_old], t, default)  # eq. 3 over the states
        q = np.empty((n_new, p + n_new))
        q[:, :p] = rows[:, :p]
        q[:, p:] = transfer_q(rows[:, p:].T, t, default).T  # and over the target states
        # A new state offers a target where one of its old states offered one of the target's.
        moved = (t > 0).astype(np.int64)
        targets = (moved.T @ self.targets_[:n_old, :n_old].astype(np.int64) @ moved) > 0
        np.fill_diagonal(targets, False)
        self.q_, self.targets_ = q, targets

    def _resegment(self, policy_b: bool) -> list[Split]:
        segmentation = self.segmentation_
        old_labels = segmentation.labels[: self.store_.n].copy()
        n_old = segmentation.n_states
        splits = segmentation.reward_resegment() if policy_b else []
        splits += segmentation.resegment()
        if splits:
            self._transfer(old_labels, n_old)
        return splits

    def _macro_reward(self, macro: _Macro, success: bool, terminated: bool) -> float:
        cfg = self.config
        if cfg.reward_source == "environment":
            return macro.env_reward
        if success:
            return cfg.goal_reward
        if terminated and cfg.failure_reward is not None:
            return cfg.failure_reward
        return cfg.action_reward

    def train(
        self, env: gym.Env, trials: int, callback: Callable[[int, dict[str, Any]], Any] | None = None
    ) -> TrainingLog:
        """Learn for `trials` trials (episodes); training continues where a previous call stopped.

        Each trial resets the environment with a seed derived from the agent's seed and the
        trial's number, so a run is reproducible and can be resumed from a saved agent.

        Args:
            env: the task; its spaces must equal the agent's.
            trials: number of trials to run.
            callback: called after every trial as callback(trial, row) with the log row; a
                return value of False stops training early.
        """
        if not isinstance(trials, int) or trials < 0:
            raise ValueError(f"trials={trials!r} must be a non-negative integer")
        if env.observation_space != self.observation_space or env.action_space != self.action_space:
            raise ValueError(
                f"the environment's spaces {env.observation_space}, {env.action_space} differ from the agent's "
                f"{self.observation_space}, {self.action_space}"
            )
        if not hasattr(self, "q_"):
            self._initialise()
        log = TrainingLog()
        for _ in range(trials):
            start = time.perf_counter()
            trial = self.trials_done_
            success, steps, env_return = self._run_trial(env, trial)
            self.trials_done_ += 1
            row = {
                "trial": trial,
                "success": success,
                "steps": steps,
                "env_return": env_return,
                "n_states": self.segmentation_.n_states,
                "n_data": self.store_.n,
                "wall_time_s": time.perf_counter() - start,
            }
            log.append(row)
            if callback is not None and callback(trial, row) is False:
                break
        return log

    def _run_trial(self, env: gym.Env, trial: int) -> tuple[bool, int, float]:
        cfg = self.config
        obs, _ = env.reset(seed=trial_seed(self.seed, trial))
        s = self._check_observation(obs)
        state = self.segmentation_.classify(s)
        macro = self._choose(state, s, explore=True)
        steps, env_return = 0, 0.0
        transitions: list[MacroTransition] = []
        while True:
            primitive = self._primitive(macro, s)
            obs, reward, terminated, truncated, _ = env.step(primitive)
            s_next = self._check_observation(obs)
            steps += 1
            env_return += float(reward)
            macro.steps += 1
            macro.env_reward += float(reward)
            if self._lost(s) == self._lost(s_next):  # a visibility change is no gradient (DESIGN 2)
                index, _ = self.segmentation_.add(primitive, s, (s_next - s) / cfg.dt_s, state)
                macro.data.append(index)
            next_state = self.segmentation_.classify(s_next)
            success = is_success(terminated, float(reward), cfg.success_when)
            done = terminated or truncated
            if next_state != macro.state or done or macro.steps >= cfg.max_macro_steps:
                reward = self._macro_reward(macro, success, terminated)
                self._q_update(macro.state, macro.action, reward, next_state, s_next, terminated, macro.steps)
                primitive_or_none = macro.action if macro.target is None else None
                transitions.append((macro.start, primitive_or_none, macro.target, reward, s_next, terminated, macro.steps))
                if (
                    cfg.action_mode == "paper"
                    and next_state != macro.state
                    and not done
                    and not any(self._lost(s)) and not any(self._lost(s_next))
                ):
                    self._add_target(macro.state, next_state, macro.action)
                if macro.data:
                    self.store_.record_outcome(np.array(macro.data), success)
                if self._resegment(policy_b=done):
                    next_state = self.segmentation_.classify(s_next)
                if done:
                    self._replay_after_trial(transitions)
                    return success, steps, env_return
                macro = self._choose(next_state, s_next, explore=True)
            s, state = s_next, next_state

    # ------------------------------------------------------------------ acting
    def act(self, observation: Any, explore: bool = False) -> int:
        """The primitive to execute for an observation, following the learned macro actions.

        The agent remembers the action in progress and chooses a new one when the state changes
        (or the step cap is reached); call `reset_policy()` at the start of each episode.
        """
        self._require_fitted()
        s = self._check_observation(observation)
        state = self.segmentation_.classify(s)
        macro = self._policy_macro
        if macro is None or macro.state != state or macro.steps >= self.config.max_macro_steps:
            macro = self._policy_macro = self._choose(state, s, explore)
        macro.steps += 1
        return self._primitive(macro, s)

    def reset_policy(self) -> None:
        """Forget the action in progress (start of a new episode for `act`)."""
        self._policy_macro = None

    # ------------------------------------------------------------------ persistence
    def save(self, path: str | Path) -> Path:
        """Save as plain data: `path/agent.json` (configuration, spaces, scalars) and `path/agent.npz`."""
        self._require_fitted()
        folder = Path(path)
        segmentation_arrays, segmentation_values = self.segmentation_.state_arrays()
        arrays = {**self.store_.arrays(), **segmentation_arrays, "q": self.q_, "targets": self.targets_}
        if self.memory_ is not None:
            arrays.update(self.memory_.arrays())
        box = self.observation_space
        document = {
            "format": FORMAT,
            "seed": self.seed,
            "config": asdict(self.config),
            "observation_space": {"low": box.low.tolist(), "high": box.high.tolist(), "dtype": str(box.dtype)},
            "action_space": {"n": self.n_primitives},
            "trials_done": self.trials_done_,
            "rng_state": self.rng_.bit_generator.state,
            "segmentation": segmentation_values,
        }
        write_npz(folder / "agent.npz", arrays)
        write_json(folder / "agent.json", document)
        return folder

    @classmethod
    def load(cls, path: str | Path) -> ISSAgent:
        """Load a model saved by `save`; a missing, corrupt or foreign file raises and builds nothing."""
        folder = Path(path)
        document = read_json(folder / "agent.json")
        if not isinstance(document, dict) or document.get("format") != FORMAT:
            raise ValueError(f"{folder / 'agent.json'} is not an issrl ISSAgent model (format tag {FORMAT!r} missing)")
        arrays = read_npz(folder / "agent.npz")
        try:
            box = document["observation_space"]
            observation_space = spaces.Box(
                low=np.array(box["low"], dtype=box["dtype"]), high=np.array(box["high"], dtype=box["dtype"]), dtype=box["dtype"]
            )
            action_space = spaces.Discrete(int(document["action_space"]["n"]))
            agent = cls(observation_space, action_space, int(document["seed"]), **document["config"])
            agent._restore(document, arrays)
        except (KeyError, TypeError, IndexError) as exc:
            raise ValueError(f"{folder} holds an incomplete or inconsistent ISSAgent model: {exc!r}") from None
        return agent

    def _restore(self, document: dict[str, Any], arrays: dict[str, np.ndarray]) -> None:
        """Rebuild the learned state from saved arrays, checking that they fit together."""
        cfg = self.config
        n = len(arrays["data_s"])
        dim, p = self.observation_space.shape[0], self.n_primitives
        n_states = int(document["segmentation"]["n_states"])
        expected = {
            "data_s": (n, dim), "data_sdot": (n, dim), "data_primitive": (n,), "data_count": (n,),
            "data_goal_count": (n,), "data_other_count": (n,), "labels": (n,),
            "q": (n_states, p + n_states), "targets": (n_states, n_states),
        }
        for name, shape in expected.items():
            if arrays[name].shape != shape:
                raise ValueError(f"saved array {name!r} has shape {arrays[name].shape}, expected {shape}")
        primitives = arrays["data_primitive"].astype(np.int64)
        if n and (primitives.min() < 0 or primitives.max() >= p):
            raise ValueError("saved primitives are out of range")
        rng = np.random.default_rng(self.seed)
        rng.bit_generator.state = document["rng_state"]
        store = DataStore.from_arrays(arrays, self._weights(), p, cfg.eps, cfg.beta, cfg.max_data)
        self.rng_ = rng
        segmentation = self._new_segmentation(store)
        segmentation.restore(arrays, document["segmentation"])
        memory = MacroMemory.from_arrays(arrays, cfg.replay_memory, dim) if cfg.replay_memory else None
        self.store_, self.segmentation_, self.memory_ = store, segmentation, memory
        self.q_ = arrays["q"].astype(np.float64)
        self.targets_ = arrays["targets"].astype(bool)
        self.trials_done_ = int(document["trials_done"])
        self._policy_macro = None


def q_learning_update(q: float, reward: float, next_value: float, alpha: float, gamma: float, terminal: bool) -> float:
    """Eq. 1: (1 - alpha) Q(s, a) + alpha (r + gamma max_a' Q(s', a')); r alone when s' is terminal.

    >>> round(q_learning_update(0.0, -0.1, 1.0, alpha=0.5, gamma=0.9, terminal=False), 10)
    0.4
    """
    target = reward if terminal else reward + gamma * next_value
    return (1.0 - alpha) * q + alpha * target


def eq2_primitive(
    target: np.ndarray,
    s: np.ndarray,
    primitives: np.ndarray,
    coef: np.ndarray,
    intercept: np.ndarray,
    weights: np.ndarray,
    horizon_s: float = 1.0,
) -> int:
    """Eq. 2: the primitive whose predicted gradient is closest to the desired one (4.3).

    m_d = argmin_m |sdot_d - (A_m s + b_m)|_W^2, with sdot_d = (s_d - s) / horizon_s.

    Args:
        target: s_d, the target state's representative.
        s: the current sensor output s_j.
        primitives: the primitives that have a local model here, shape (k,).
        coef, intercept: their models' A (k, dim, dim) and b (k, dim).
        weights: the norm's per-feature weights.
        horizon_s: time over which the desired gradient should close the gap (1: the paper's form).
    """
    desired = (np.asarray(target) - s) / horizon_s
    gap = (np.matmul(coef, s) + intercept - desired) * weights
    return int(primitives[np.einsum("ij,ij->i", gap, gap).argmin()])


def is_success(terminated: bool, reward: float, success_when: str) -> bool:
    """Whether a step that ended a trial reached the goal: a terminating step that paid a positive
    reward ("positive_reward": the soccer task's goal, not its ball out of play), or any
    termination ("terminated": MountainCar, Acrobot)."""
    return terminated and (success_when == "terminated" or reward > 0.0)


def check_success_rule(success_when: str) -> str:
    """`success_when` if it is one of `SUCCESS_RULES`, else a ValueError naming it."""
    _check_choice("success_when", success_when, SUCCESS_RULES)
    return success_when


def _check_choice(name: str, value: Any, choices: tuple[str, ...]) -> None:
    if value not in choices:
        raise ValueError(f"{name}={value!r} is not one of {list(choices)}")


def _check_range(name: str, value: Any, low: float, high: float, open_ends: bool = False) -> None:
    number = float(value)
    inside = low < number < high if open_ends else low <= number <= high
    if not (math.isfinite(number) and inside):
        bounds = f"({low}, {high})" if open_ends else f"[{low}, {high}]"
        raise ValueError(f"{name}={value!r} must lie in {bounds}")

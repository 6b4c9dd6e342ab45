"""The settings of the paper's learner (`issrl.agent.ISSAgent`), one owner for each.

Every distance is in the weighted norm |x|_W = sqrt(sum_k (w_k x_k)^2) of section 4.1, and every
gradient is per `dt_s` seconds, so thresholds are in weighted units. The soccer task's values of
these settings are `issrl.experiments.config.SOCCER_AGENT_DEFAULTS`; nothing else sets defaults.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from issrl.segmentation.segmentation import REWARD_CUTS, SPLIT_POLICIES
from issrl.trials import check_success_rule

__all__ = ["ACTION_MODES", "DISCOUNTS", "ISSConfig", "REWARD_CREDITS"]

ACTION_MODES = ("paper", "primitive")
DISCOUNTS = ("per_action", "per_step")
REWARD_CREDITS = ("action", "trial")


@dataclass(frozen=True)
class ISSConfig:
    """Hyperparameters of `ISSAgent`: Q-learning (eq. 1), data (4.1), segmentation (4.2), actions (4.3)."""

    action_mode: str = "primitive"
    """"paper": target states where all objects are visible, primitives where one is lost (4.3);
    "primitive" (the default; measured better on every task here, README): every action is a
    primitive repeated until the state changes."""
    alpha: float = 0.25
    """Learning rate of eq. 1."""
    gamma: float = 0.9
    """Discount factor of eq. 1, per action (macro action) or per control step (see `discount`)."""
    discount: str = "per_action"
    """"per_action": gamma once per macro action, eq. 1 as written; "per_step" (beyond the paper,
    semi-Markov Q-learning): gamma to the power of the action's duration in control steps, so a
    long wait costs time (an action that only idles is no longer as good as one that scores soon)."""
    epsilon: float = 0.0
    """Share of random actions (section 6: 10 %). The default 0 explores by optimism instead:
    never-tried actions keep `initial_q` = 0, above what the negative action reward leaves for
    tried ones, and no random action spoils a trial of many decisions (README, the ablation)."""
    goal_reward: float = 1.0
    """Reward of an action that reaches the goal (section 6)."""
    action_reward: float = -0.1
    """Reward of every other action (section 6)."""
    time_cost: float = 0.0
    """Beyond the paper: a cost per control step, charged for every step an action lasts
    (discounted within it: c (1 + gamma + ... + gamma^(k-1)) for k steps), on top of
    `action_reward`. Needs discount "per_step"; then endless acting is worth -c / (1 - gamma)
    whatever the number of decisions, so values do not depend on how often the state changes
    (docs/research-log.md, "On `paper` starts"). 0: none, the paper's rewards."""
    failure_reward: float | None = None
    """Reward of an action that ends the trial without the goal (the soccer task: ball out of
    play). None: `action_reward`, the paper's "otherwise" (which makes failing cheaper than
    going on); a value well below the return of going on makes failure unattractive."""
    success_when: str = "terminated"
    """What counts as reaching the goal (`issrl.trials.is_success`): "terminated" (the episode
    reached a terminal state, not a time limit: MountainCar, Acrobot, the point task) or
    "positive_reward" (a terminating step paid > 0: the soccer task, whose failures terminate too)."""
    initial_q: float = 0.0
    """Q of actions never tried, and of states that hold no data after a split."""
    eps: float | None = None
    """Similarity threshold of the merge rule (4.1). None (scale-free): `EPS_STEPS` times the
    median length of one control step in the first trial (`issrl.learner.scales`)."""
    beta: float = 0.7
    """Share of the stored gradient kept on a merge (4.1): sdot_i <- (1 - beta) sdot_j + beta sdot_i."""
    max_data: int = 100_000
    """Hard bound on stored data; beyond it every observation merges into its nearest datum."""
    feature_weights: tuple[float, ...] | None = None
    """Weights of the norm; None: 1 / (high - low) of the observation space's bounds."""
    dt_s: float = 1.0
    """Time step of the gradient, sdot = (s' - s) / dt_s (1: per control step)."""
    gradient_window: int = 1
    """Control steps of one primitive a datum's gradient is fitted over (`issrl.learner.gradients`):
    1, the one-step difference stored at s; W > 1, the least-squares slope of the last W + 1
    outputs, stored at their mean (a sensor noise of sigma leaves sqrt(12 / ((W + 1)((W + 1)^2 -
    1))) sigma / dt in it, against sqrt(2) sigma / dt)."""
    noise_aware: bool = False
    """Estimate the sensor noise from the first trial and widen the merge radius and policy A's
    variance threshold by it (`issrl.learner.noise`); False: the thresholds as set."""
    variance_threshold: float | None = None
    """Policy A: a region splits while some primitive's unbiased residual variance exceeds this.
    None (scale-free): the square of `GRADIENT_SHARE` times the median gradient length of the
    first trial (`issrl.learner.scales`)."""
    prediction_factor: float = 9.0
    """A datum whose squared prediction error exceeds prediction_factor x variance_threshold
    triggers a refit of its region."""
    min_model_data: int | None = None
    """Data of one primitive in one region needed for its local model; None: 2 (dim + 1). Never
    below dim + 2, where the unbiased residual variance first exists (see `model_data`)."""
    min_region_data: int = 24
    """No split leaves a region with fewer data: splitting settles."""
    min_outcome_support: int = 3
    """Policy B needs this many goal and this many non-goal outcomes of one primitive in a region."""
    split_by: tuple[str, ...] = ("motion", "reward", "value")
    """The policies that split states (4.2): "prediction" (A: a primitive's local model misfits)
    and "reward" (B: a primitive led both to the goal and elsewhere); beyond the paper, after
    U-Tree, "value" (the returns that followed a primitive differ between the halves) and "action"
    (the halves prefer different primitives), and "motion" (a sensor output's motion reverses, or
    a primitive's motion of it stops, across a threshold: `issrl.segmentation.motion`). Without
    "prediction" misfits no longer split states; the local models are then fitted only where
    eq. 2 reads them (the "paper" mode). The default is the motion split, policy B and the value
    split: with backward replay, and the motion cuts binding new places (`Segmentation.classify`),
    MountainCar-v0 reached 80 % after a median 39 episodes over 40 seeds (tile coding 46) and
    Acrobot-v1 on every seed (34; tile coding 26). Policy A splitting too made both slower
    (session 15, before the cuts bound: 54 and 92 episodes against 40 and 52). The price is the
    tests' point task, where the motion split's stops cut the walls but less well than policy A:
    0.615 against 0.76 over 20 seeds (docs/research-log.md, "The motion split's cuts bind"). The soccer task's
    learners set their own (`issrl.experiments.config.SOCCER_AGENT_DEFAULTS`)."""
    value_split_p: float = 0.01
    """The value split keeps a split when a Kolmogorov-Smirnov test on the halves' mean returns
    per datum gives p <= this (the action split uses it too). 0.01 was the best level measured
    on MountainCar-v0 seeds 0-9 with backward replay, with the returns of cut trials ending at 0
    (0.0001-0.05) and going on (0.001-0.2; docs/research-log.md, "Returns of trials cut by the time limit")."""
    min_goal_share_gap: float = 0.3
    """Policy B keeps a split only if the halves' goal shares differ by at least this much."""
    reward_split_p: float | None = None
    """None: policy B keeps a split when the halves' goal shares differ by `min_goal_share_gap`
    (our reading of 4.2). A level (beyond the paper): it keeps a split when Fisher's exact test on
    the halves' goal and other outcomes gives p <= this, so rare goals split too."""
    reward_credit: str = "action"
    """Which data policy B credits with an outcome: "action" (our reading of 4.2: the data of the
    action that reached the goal or did not); "trial" (beyond the paper): every datum stored in a
    trial, with the trial's outcome, so the whole push that ended in a goal counts as goal-leading,
    not only its last action."""
    reward_cut: str = "two_means"
    """How policy B divides a state (`issrl.segmentation.segmentation.REWARD_CUTS`): "two_means"
    (2-means seeded at the goal-leading and other data's centroids, our reading of 4.2) or
    "oblique" (beyond the paper: the threshold along a scaled feature or the difference of two
    that best separates the goal outcomes, `issrl.segmentation.cuts`)."""
    max_states: int = 300
    """The partition never grows past this many states."""
    max_macro_steps: int = 60
    """An action that has not changed the state after this many steps ends (4.1)."""
    cut_margin: float | None = None
    """Beyond the paper: after an action of one repeated primitive is cut by `max_macro_steps` in
    the state it started in, having moved the sensor output by more than the merge radius since it
    began, the primitive goes on (as a new action, its value updated) unless another offered
    action's value is higher by more than this; one that moved nothing (STOP at rest, backing into
    a wall) is chosen afresh. None: a fresh choice at every cut, which in a state the robot stays
    in for long hands every cut to a primitive whose stale value is a hair higher, so no
    primitive runs long enough to be credited with a goal (docs/research-log.md, "Actions that outlast the step
    cap")."""
    lost_position_features: tuple[int, ...] = ()
    """Features that read +-L when their object is lost (the soccer task: (0, 2))."""
    lost_position_threshold: float = 1.5
    """A feature listed above with |value| >= this marks its object as lost."""
    replay_backward: bool = True
    """Beyond the paper (docs/design.md): after each trial, apply eq. 1 again to the trial's macro
    transitions from the last to the first, so a goal's value is passed back along the whole
    trial in one pass, shrunk by alpha and gamma at each action (Lin's backward experience replay;
    the default, with the value split). False: the paper's one update per action."""
    replay_memory: int = 0
    """Beyond the paper (docs/design.md): macro transitions remembered for Dyna-style replay (0: none)."""
    replay_samples: int = 0
    """Remembered transitions replayed through eq. 1 after each trial, drawn at random."""
    plan_memory: int = 0
    """Beyond the paper (`issrl.learner.planning`): control steps remembered (a ring buffer, saved
    with the model) and, after each trial, re-cut into macro actions under the current states and
    planned by value iteration. 0: no planning, the paper's eq. 1 alone. Needs the "primitive"
    action mode (a target-state action is not a run of one primitive)."""
    grid_after: int | None = None
    """Beyond the paper (`issrl.learner.return_grid`): the states are one cell for this many trials,
    whose control steps are recorded with their returns, then the product grid of the axis cuts
    those returns support (the value differs), with the values started afresh; the segmentation
    (`split_by`, policies A and B) is then not used. Needs rewards per control step (`step_rewards`)
    and the "primitive" action mode. None: the paper's segmentation. `iss-return-grid` sets 300:
    on `paper` starts (10 seeds, 1,500 trials) the medians over the last 200 were 11.75 %, 20.25 %
    and 15.5 % after 150, 300 and 500 trials (before the bound of two cuts a feature; `iss-oblique`:
    12.25 %); rebuilding the grid again later did worse (docs/research-log.md, "States from the returns")."""
    grid_lost_sides: bool = False
    """Beyond the paper (`issrl.learner.return_grid`): with `grid_after`, the grid also cuts at 0
    each of `lost_position_features` that its returns leave uncut, so that it tells on which side
    an object is or was lost (section 5: a lost object reads a constant whose sign is that side).
    `iss-lost-sides` sets it (docs/research-log.md, "The lost objects' sides")."""
    grid_sides_first: bool = False
    """Beyond the paper (`issrl.learner.return_grid`): with `grid_lost_sides`, those features are
    cut at 0 from the first trial, so the recorded trials run over the cells of their signs (on the
    soccer task four: which side the ball and the goal are on), not over one cell; the grid from
    the returns comes after `grid_after` trials as before. `iss-sides-first` sets it (docs/research-log.md,
    "The sides from the first trial")."""
    grid_action_cuts: bool = False
    """Beyond the paper (`issrl.learner.return_grid`): with `grid_after`, the grid drops the cuts
    across which the return only shifts, the primitives comparing alike and taken in the same
    shares on both sides (on `paper` starts, the goal's size: the distance to the goal).
    `iss-action-cuts`, the default learner, sets it over `iss-lost-sides` (docs/research-log.md,
    "Which of the grid's cuts the action needs")."""

    def __post_init__(self) -> None:
        _check_choice("action_mode", self.action_mode, ACTION_MODES)
        _check_choice("discount", self.discount, DISCOUNTS)
        _check_choice("reward_credit", self.reward_credit, REWARD_CREDITS)
        _check_choice("reward_cut", self.reward_cut, REWARD_CUTS)
        check_success_rule(self.success_when)
        for name in ("alpha", "gamma", "epsilon"):
            _check_range(name, getattr(self, name), 0.0, 1.0)
        _check_range("beta", self.beta, 0.0, 1.0, open_ends=True)
        for name in ("eps", "dt_s", "variance_threshold", "prediction_factor"):
            if name in ("eps", "variance_threshold") and getattr(self, name) is None:
                continue
            if not (_is_number(getattr(self, name)) and math.isfinite(getattr(self, name)) and getattr(self, name) > 0):
                raise ValueError(f"{name}={getattr(self, name)!r} must be a positive finite number")
        _check_range("value_split_p", self.value_split_p, 0.0, 1.0, open_ends=True)
        if self.reward_split_p is not None:
            _check_range("reward_split_p", self.reward_split_p, 0.0, 1.0, open_ends=True)
        if self.failure_reward is not None and not (_is_number(self.failure_reward) and math.isfinite(self.failure_reward)):
            raise ValueError(f"failure_reward={self.failure_reward!r} must be finite or None")
        if self.min_model_data is not None and (not _is_count(self.min_model_data) or self.min_model_data < 1):
            raise ValueError(f"min_model_data={self.min_model_data!r} must be a positive integer or None")
        _check_flag("noise_aware", self.noise_aware)
        for name in ("max_data", "gradient_window", "min_region_data", "min_outcome_support", "max_states", "max_macro_steps"):
            value = getattr(self, name)
            if not _is_count(value) or value < 1:
                raise ValueError(f"{name}={value!r} must be a positive integer")
        for name in ("replay_memory", "replay_samples"):
            value = getattr(self, name)
            if not _is_count(value) or value < 0:
                raise ValueError(f"{name}={value!r} must be a non-negative integer")
        if not _is_count(self.plan_memory) or self.plan_memory < 0:
            raise ValueError(f"plan_memory={self.plan_memory!r} must be a non-negative integer")
        if self.cut_margin is not None:
            _check_non_negative("cut_margin", self.cut_margin, " or None")
        _check_non_negative("time_cost", self.time_cost)
        if self.time_cost and self.discount != "per_step":
            raise ValueError(f"time_cost={self.time_cost} needs discount='per_step', not {self.discount!r}")
        if self.time_cost and self.plan_memory:
            raise ValueError(f"time_cost={self.time_cost} is not charged by planning; set plan_memory=0")
        if self.plan_memory and self.action_mode != "primitive":
            raise ValueError(f"plan_memory={self.plan_memory} needs action_mode='primitive', not {self.action_mode!r}")
        if self.grid_after is not None:
            if not _is_count(self.grid_after) or self.grid_after < 1:
                raise ValueError(f"grid_after={self.grid_after!r} must be a positive integer or None")
            if self.action_mode != "primitive" or self.plan_memory:
                raise ValueError(f"grid_after={self.grid_after} needs action_mode='primitive' and plan_memory=0")
            self.step_rewards()
        _check_flag("grid_lost_sides", self.grid_lost_sides)
        _check_flag("grid_action_cuts", self.grid_action_cuts)
        _check_flag("grid_sides_first", self.grid_sides_first)
        if self.grid_sides_first and not self.grid_lost_sides:
            raise ValueError("grid_sides_first=True needs grid_lost_sides=True, not False")
        if self.grid_action_cuts and self.grid_after is None:
            raise ValueError("grid_action_cuts=True needs grid_after, not None")
        if self.noise_aware and self.grid_after is not None:
            raise ValueError(f"noise_aware=True widens the segmentation's thresholds, which "
                             f"grid_after={self.grid_after} does not use; set grid_after=None")
        if self.grid_lost_sides and (self.grid_after is None or not self.lost_position_features):
            raise ValueError(f"grid_lost_sides=True needs grid_after and lost_position_features, not "
                             f"grid_after={self.grid_after!r}, lost_position_features={self.lost_position_features!r}")
        split_by = tuple(self.split_by) if isinstance(self.split_by, list | tuple) else (self.split_by,)
        unknown = [p for p in split_by if p not in SPLIT_POLICIES]
        if unknown or len(set(split_by)) != len(split_by):
            raise ValueError(f"split_by={self.split_by!r} must list distinct policies of {list(SPLIT_POLICIES)}")
        object.__setattr__(self, "split_by", split_by)
        if self.replay_samples and not self.replay_memory:
            raise ValueError(f"replay_samples={self.replay_samples} needs replay_memory > 0 to draw from")
        _check_flag("replay_backward", self.replay_backward)
        for name in ("goal_reward", "action_reward", "initial_q", "lost_position_threshold", "min_goal_share_gap"):
            if not (_is_number(getattr(self, name)) and math.isfinite(getattr(self, name))):
                raise ValueError(f"{name}={getattr(self, name)!r} must be finite")
        if self.feature_weights is not None:
            weights = np.asarray(self.feature_weights, dtype=np.float64)
            if weights.ndim != 1 or not np.all(np.isfinite(weights)) or np.any(weights <= 0):
                raise ValueError(f"feature_weights={self.feature_weights!r} must be positive finite numbers")
            object.__setattr__(self, "feature_weights", tuple(float(w) for w in weights))
        object.__setattr__(self, "lost_position_features", tuple(int(k) for k in self.lost_position_features))

    def action_discount(self, steps: Any) -> Any:
        """The discount of an action of `steps` control steps in eq. 1 (see `discount`): gamma**steps
        per step, gamma per action; elementwise over an array of durations.

        >>> ISSConfig(gamma=0.9).action_discount(3), ISSConfig(gamma=0.9, discount="per_step").action_discount(2)
        (0.9, 0.81)
        """
        if self.discount == "per_step":
            return self.gamma**steps
        return self.gamma if np.isscalar(steps) else np.full(np.shape(steps), self.gamma)

    @property
    def failure(self) -> float:
        """The reward of an action that ends the trial without the goal: `failure_reward`, or the
        paper's `action_reward` when that is None.

        >>> ISSConfig().failure, ISSConfig(failure_reward=-1.0).failure
        (-0.1, -1.0)
        """
        return self.action_reward if self.failure_reward is None else self.failure_reward

    def step_rewards(self) -> dict[str, float]:
        """The rewards per control step whose returns rate a grid's cuts (`grid_after`, and the
        diagnosis's cut support): the discount, the cost of a step, and the goal and failure
        rewards. Only values per control step have them: a reward per action depends on the
        states that cut the actions.

        >>> ISSConfig(discount="per_step", gamma=0.99, action_reward=0.0, time_cost=0.01).step_rewards()
        {'gamma': 0.99, 'step_cost': 0.01, 'goal_reward': 1.0, 'failure_reward': 0.0}
        """
        if self.discount != "per_step" or self.action_reward != 0.0:
            raise ValueError(
                f"returns per control step need discount='per_step' and action_reward=0 (as iss-persist-time), "
                f"not discount={self.discount!r}, action_reward={self.action_reward}"
            )
        return {"gamma": self.gamma, "step_cost": self.time_cost, "goal_reward": self.goal_reward,
                "failure_reward": self.failure}

    def model_data(self, dim: int) -> int:
        """Data of one primitive in one region that its local model needs, for `dim` features."""
        return max(self.min_model_data or 2 * (dim + 1), dim + 2)

    @classmethod
    def from_dict(cls, values: dict[str, Any]) -> ISSConfig:
        """Build from a mapping, refusing unknown names with the list of known ones."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise ValueError(f"unknown hyperparameter(s) {unknown}; known: {sorted(known)}")
        values = dict(values)
        for name in ("feature_weights", "lost_position_features", "split_by"):
            if isinstance(values.get(name), list):
                values[name] = tuple(values[name])
        return cls(**values)


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _is_count(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _check_non_negative(name: str, value: Any, alternative: str = "") -> None:
    if not (_is_number(value) and math.isfinite(value) and value >= 0):
        raise ValueError(f"{name}={value!r} must be a non-negative finite number{alternative}")


def _check_flag(name: str, value: Any) -> None:
    if not isinstance(value, bool):
        raise ValueError(f"{name}={value!r} must be true or false")


def _check_choice(name: str, value: Any, choices: tuple[str, ...]) -> None:
    if value not in choices:
        raise ValueError(f"{name}={value!r} is not one of {list(choices)}")


def _check_range(name: str, value: Any, low: float, high: float, open_ends: bool = False) -> None:
    if not _is_number(value):
        raise ValueError(f"{name}={value!r} is not a number")
    number = float(value)
    inside = low < number < high if open_ends else low <= number <= high
    if not (math.isfinite(number) and inside):
        bounds = f"({low}, {high})" if open_ends else f"[{low}, {high}]"
        raise ValueError(f"{name}={value!r} must lie in {bounds}")

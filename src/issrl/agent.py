"""The learner: Q-learning over incrementally segmented states (Takahashi, Asada & Hosoda, 1996).

Sections 2-4 of the paper, for any Gymnasium task with a 1-D Box observation (the sensor space)
and a Discrete action space (the action primitives). `ISSAgent` is the macro-action loop that
joins three parts (`issrl.learner`):

1. the **state space** (`SegmentedStates`): every control step's (primitive, sensor output,
   gradient) goes into the data store (4.1) and is checked against its region's local model;
   inconsistent regions are refitted and split (policy A, 4.2), and regions whose primitive led
   both to the goal and elsewhere are split by the reward (policy B, 4.2);
2. **action generation** (`ActionGenerator`, 4.3): an action is a sequence of primitives until
   the state changes; in the "paper" mode a state with every object in view offers its observed
   successor states as target states, driven to by eq. 2 with the state's local models, plus the
   primitives; where an object is lost the action is one primitive repeated;
3. the **values** (`QValues`): eq. 1 once per action, with the paper's rewards (+1 at the goal,
   -0.1 for any other action) and 10 % random actions (section 6); after each re-segmentation
   the new states' values are the count-weighted mix of the old (eq. 3, 4).

`ISSConfig`'s defaults go beyond the paper where that measured better on the gym tasks (README):
primitive actions, optimistic exploration instead of random actions, the value split beside
policies A and B, and each trial replayed backwards through eq. 1.

The state space is a constructor argument: `states=FixedStates(Grid319())` runs the same loop on a
hand-designed partition (the `grid319` baseline), `states=FrozenStates(trained.states_)`
Q-learning on a learned partition that no longer changes.
"""

from __future__ import annotations

import math
from dataclasses import asdict
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from issrl.learner.action_generation import ActionGenerator, Macro, eq2_primitive
from issrl.learner.config import ISSConfig
from issrl.learner.gradients import GradientWindow
from issrl.learner.noise import noisy_thresholds, sensor_noise
from issrl.learner.planning import Rewards, TrajectoryMemory, plan_values
from issrl.learner.replay import MacroMemory, MacroTransition, replay
from issrl.learner.scales import Scales, scales_from_steps
from issrl.learner.return_grid import GRID_CELLS, ReturnGrid
from issrl.learner.state_space import LostObjects, SegmentedStates, StateSpace
from issrl.learner.values import QValues, q_learning_update
from issrl.persistence import read_json, read_npz, write_json, write_npz
from issrl.segmentation.datastore import DataStore
from issrl.segmentation.segmentation import RETURN_POLICIES, Segmentation
from issrl.trials import TrainingLog, TrialLearner, TrialOutcome, is_success

__all__ = ["ISSAgent", "ISSConfig", "TrainingLog", "eq2_primitive", "q_learning_update"]

FORMAT = "issrl.ISSAgent/2"
"""Tag written into every saved model; a file without it is refused (version 1 models, saved before
the learner was split into its parts, had target columns in the primitive mode too)."""


class ISSAgent(TrialLearner):
    """Incremental state space segmentation with Q-learning (the paper's method).

    Args:
        observation_space: a 1-D `Box` (the sensor space).
        action_space: a `Discrete` space (the action primitives).
        config: the settings (`ISSConfig`; None: its defaults).
        seed: seed of the agent's one random generator (and of each trial's environment reset).
        states: the state space to learn over (None: the paper's segmentation, built at the first
            `train`, or with `config.grid_after` a `ReturnGrid`; or a `FixedStates` / `FrozenStates`
            for swap experiments).

    Learned state (set by `train`): `states_`, `values_` (`q_`: columns 0..n_primitives-1 are
    primitives, column n_primitives + j the target state j; `targets_`: which targets each state
    offers), `actions_`, `trials_done_`, `memory_` (remembered macro transitions, only with
    `replay_memory`), `trajectories_` (the recorded control steps that values are planned from,
    only with `plan_memory`), `noise_` (the sensor noise read from the first trial, only with
    `noise_aware`) and `rng_`.
    """

    def __init__(
        self,
        observation_space: gym.Space,
        action_space: gym.Space,
        *,
        config: ISSConfig | None = None,
        seed: int = 0,
        states: StateSpace | None = None,
    ) -> None:
        if not isinstance(observation_space, spaces.Box) or len(observation_space.shape) != 1:
            raise TypeError(f"observation_space must be a 1-D gymnasium.spaces.Box, got {observation_space!r}")
        if not isinstance(action_space, spaces.Discrete):
            raise TypeError(f"action_space must be gymnasium.spaces.Discrete, got {action_space!r}")
        if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
            raise ValueError(f"seed={seed!r} must be a non-negative integer")
        if config is not None and not isinstance(config, ISSConfig):
            raise TypeError(f"config must be an ISSConfig, got {config!r}")
        self.observation_space = observation_space
        self.action_space = action_space
        self.config = config if config is not None else ISSConfig()
        self.seed = seed
        self.states = states
        dim = observation_space.shape[0]
        if self.config.feature_weights is not None and len(self.config.feature_weights) != dim:
            raise ValueError(f"feature_weights has {len(self.config.feature_weights)} entries, the observation {dim}")
        for k in self.config.lost_position_features:
            if not 0 <= k < dim:
                raise ValueError(f"lost_position_features entry {k} is outside the observation's {dim} features")
        self.trials_done_ = 0
        self.scales_: Scales | None = None
        self.noise_: np.ndarray | None = None
        """Per-feature sensor noise estimated from the first trial (`noise_aware` only)."""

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
                "pass ISSConfig(feature_weights=(1 / typical range of each feature, ...))"
            )
        return 1.0 / span

    def _lost(self) -> LostObjects:
        return LostObjects(self.config.lost_position_features, self.config.lost_position_threshold)

    def _known_scales(self) -> Scales | None:
        """The merge radius and variance threshold in use: the settings', or the data-scaled ones
        once the first trial has given them (`issrl.learner.scales`); None until both are known."""
        cfg = self.config
        if cfg.eps is not None and cfg.variance_threshold is not None:
            return Scales(cfg.eps, cfg.variance_threshold)
        return self.scales_

    def _thresholds(self) -> Scales:
        """The thresholds to build with: the known ones, else the settings given and, for an unset
        one, 0 (nothing merges) or infinity (nothing splits by prediction) until the first trial."""
        cfg = self.config
        known = self._known_scales()
        if known is not None:
            return known
        return Scales(cfg.eps if cfg.eps is not None else 0.0,
                      cfg.variance_threshold if cfg.variance_threshold is not None else math.inf)

    def _in_use(self) -> Scales:
        """The thresholds applied: `_thresholds()`, widened by the sensor noise once it is known
        (`noise_aware`, `issrl.learner.noise`)."""
        base = self._thresholds()
        if self.noise_ is None:
            return base
        cfg = self.config
        eps, variance = noisy_thresholds(base.eps, base.variance_threshold, self.noise_, self._weights(), cfg.dt_s,
                                         cfg.gradient_window)
        return Scales(eps, variance)

    def _apply_thresholds(self) -> None:
        used = self._in_use()
        self.states_.rescale(used.eps, used.variance_threshold, self.config.prediction_factor * used.variance_threshold)

    def _resolve_noise(self, outputs: list[np.ndarray], changed: list[bool]) -> None:
        """After the first trial, the sensor noise from its outputs (`noise_aware` only)."""
        broken = np.array(changed, dtype=bool)
        found = sensor_noise(np.array(outputs), ~(broken[:-1] | broken[1:]))
        if found is not None:
            self.noise_ = found
            self._apply_thresholds()

    def _resolve_scales(self, steps: list[np.ndarray]) -> None:
        """After a trial, the data-scaled thresholds from its steps (unset settings only)."""
        cfg = self.config
        found = scales_from_steps(np.array(steps).reshape(-1, self.observation_space.shape[0]), self._weights(), cfg.dt_s)
        if found is None:
            return
        self.scales_ = Scales(
            cfg.eps if cfg.eps is not None else found.eps,
            cfg.variance_threshold if cfg.variance_threshold is not None else found.variance_threshold,
        )
        self._apply_thresholds()

    def _segmented_states(self, store: DataStore, rng: np.random.Generator) -> SegmentedStates:
        cfg = self.config
        variance_threshold = self._in_use().variance_threshold
        segmentation = Segmentation(
            store,
            variance_threshold=variance_threshold,
            prediction_threshold=cfg.prediction_factor * variance_threshold,
            min_model_data=cfg.model_data(store.dim),
            min_region_data=cfg.min_region_data,
            min_outcome_support=cfg.min_outcome_support,
            min_goal_share_gap=cfg.min_goal_share_gap,
            max_states=cfg.max_states,
            rng=rng,
            split_by=cfg.split_by,
            reward_split_p=cfg.reward_split_p,
            value_split_p=cfg.value_split_p,
            fit_models="prediction" in cfg.split_by or cfg.action_mode == "paper",
            reward_cut=cfg.reward_cut,
        )
        return SegmentedStates(store, segmentation, self._lost(), GradientWindow(cfg.gradient_window, cfg.dt_s))

    def _return_grid(self) -> ReturnGrid:
        cfg = self.config
        assert cfg.grid_after is not None
        sides = tuple(cfg.lost_position_features) if cfg.grid_lost_sides else ()
        return ReturnGrid(self.observation_space.shape[0], self.n_primitives, cfg.grid_after, GRID_CELLS,
                          **cfg.step_rewards(), sides=sides, action_cuts=cfg.grid_action_cuts,
                          sides_first=cfg.grid_sides_first)

    def _initialise(self) -> None:
        cfg = self.config
        self.rng_ = np.random.default_rng(self.seed)
        if self.states is None and cfg.grid_after is not None:
            self.states_: StateSpace = self._return_grid()
        elif self.states is None:
            store = DataStore(self._weights(), self.n_primitives, self._in_use().eps, cfg.beta, cfg.max_data)
            self.states_ = self._segmented_states(store, self.rng_)
        else:
            self.states_ = self.states
        self.values_ = QValues(self.states_.n_states, self.n_primitives, cfg.initial_q, cfg.action_mode == "paper")
        self.actions_ = ActionGenerator(
            cfg.action_mode, self.n_primitives, cfg.epsilon, self._lost(), self._weights(), cfg.cut_margin
        )
        dim = self.observation_space.shape[0]
        self.memory_ = MacroMemory(cfg.replay_memory, dim) if cfg.replay_memory else None
        self.trajectories_ = TrajectoryMemory(cfg.plan_memory, dim) if cfg.plan_memory else None
        self._policy_macro: Macro | None = None

    def _require_fitted(self) -> None:
        if not hasattr(self, "values_"):
            raise RuntimeError("this ISSAgent has not been trained yet: call train(env, trials) first")

    # ------------------------------------------------------------------ queries
    @property
    def size(self) -> int:
        self._require_fitted()
        return self.states_.size

    @property
    def n_states(self) -> int:
        self._require_fitted()
        return self.states_.n_states

    @property
    def n_data(self) -> int:
        self._require_fitted()
        return self.states_.n_data

    @property
    def q_(self) -> np.ndarray:
        """The action values (`values_.q`)."""
        self._require_fitted()
        return self.values_.q

    @property
    def targets_(self) -> np.ndarray:
        """Which target states each state offers (`values_.targets`)."""
        self._require_fitted()
        return self.values_.targets

    @property
    def segmentation_(self) -> Segmentation:
        """The learned segmentation (4.2), where the state space is the paper's."""
        return self._segmented().segmentation

    @property
    def store_(self) -> DataStore:
        """The data store (4.1), where the state space is the paper's."""
        return self._segmented().store

    def _segmented(self) -> SegmentedStates:
        self._require_fitted()
        if not isinstance(self.states_, SegmentedStates):
            raise TypeError(f"this ISSAgent learns over {type(self.states_).__name__}, not the paper's segmentation")
        return self.states_

    def classify(self, observation: Any) -> int:
        """The state of an observation (NN over the stored representatives, 4.2)."""
        self._require_fitted()
        return self.states_.classify(self._check_observation(observation))

    def _check_observation(self, observation: Any) -> np.ndarray:
        s = np.asarray(observation, dtype=np.float64)
        if s.shape != self.observation_space.shape:
            raise ValueError(f"observation has shape {s.shape}, expected {self.observation_space.shape}: {observation!r}")
        if not np.isfinite(s).all():
            raise ValueError(f"observation contains NaN or infinity: {observation!r}")
        return s

    # ------------------------------------------------------------------ learning
    def _q_update(
        self, state: int, action: int, reward: float, next_state: int, s_next: np.ndarray, terminal: bool, steps: int
    ) -> None:
        """Eq. 1 for a macro action of `steps` control steps that ended in `next_state` (no
        bootstrap after a termination)."""
        cfg = self.config
        next_value = float(self.values_.q[next_state, self.actions_.columns(self.values_, next_state, s_next)].max())
        self.values_.update(state, action, reward, next_value, cfg.alpha, cfg.action_discount(steps), terminal)

    def _replay_after_trial(self, trial_transitions: list[MacroTransition]) -> None:
        """Beyond the paper (docs/design.md): backward replay of the trial just ended, then remember its
        transitions and replay `replay_samples` remembered ones (by position, oldest first)."""
        cfg = self.config
        if cfg.replay_backward:
            replay(trial_transitions[::-1], self.states_, self.values_, self._q_update)
        if self.memory_ is None:
            return
        for transition in trial_transitions:
            self.memory_.remember(transition)
        if cfg.replay_samples:
            slots = self.memory_.chronological_slots()[self.rng_.integers(len(self.memory_), size=cfg.replay_samples)]
            replay(self.memory_.transitions(slots), self.states_, self.values_, self._q_update)

    def _record_returns(self, trial_data: list[list[int]], transitions: list[MacroTransition]) -> None:
        """Beyond the paper (the value split): give each action's data the discounted return from
        that action on, G_k = r_k + gamma_k G_(k+1).

        After a terminal action G is 0. A trial cut by the time limit did not end there: its tail
        is valued as endless acting at the trial's mean reward and mean discount per action,
        r_mean / (1 - gamma_mean) (-1 at the defaults' -0.1 and 0.9), not 0, which would make the
        last actions of every cut trial look as good as nearly reaching the goal (docs/research-log.md, "Returns
        of trials cut by the time limit"). With gamma_mean = 1 the tail has no finite value; it is 0.
        """
        cfg = self.config
        gammas = [cfg.action_discount(t.steps) for t in transitions]
        value = 0.0
        mean_gamma = float(np.mean(gammas)) if gammas else 1.0
        if mean_gamma < 1.0 and not transitions[-1].terminal:  # no transitions: mean_gamma is 1
            value = float(np.mean([t.reward for t in transitions]) / (1.0 - mean_gamma))
        for data, transition, gamma in zip(reversed(trial_data), reversed(transitions), reversed(gammas)):
            value = transition.reward + gamma * value
            self.states_.record_return(data, value)

    def _plan(self) -> None:
        """Beyond the paper (`issrl.learner.planning`): value iteration over every remembered step,
        re-cut into macro actions under the current states; the planned pairs replace eq. 1's values."""
        cfg = self.config
        rewards = Rewards(goal=cfg.goal_reward, failure=cfg.failure, action=cfg.action_reward)
        macros = self.trajectories_.macro_actions(self.states_, rewards, cfg.max_macro_steps)
        self.values_.q, _ = plan_values(macros, self.values_.q, self.n_primitives, cfg.action_discount(macros.steps))

    def _moving_cut(self, macro: Macro, state: int, s: np.ndarray) -> Macro | None:
        """The action just ended, if the step cap cut it in its own state and it moved the sensor
        output by more than the merge radius since it began (`ISSConfig.cut_margin`); else None."""
        if self.config.cut_margin is None or macro.state != state:
            return None
        moved = float(np.linalg.norm((s - macro.start) * self.actions_.weights))
        return macro if moved > self._in_use().eps else None

    def _action_reward(self, success: bool, terminated: bool, steps: int) -> float:
        """The reward of an action of `steps` control steps: the goal's, the failure's or the
        action's (section 6), less the time cost of its steps (`ISSConfig.time_cost`)."""
        cfg = self.config
        if success:
            reward = cfg.goal_reward
        elif terminated:
            reward = cfg.failure
        else:
            reward = cfg.action_reward
        if cfg.time_cost:
            reward -= cfg.time_cost * (steps if cfg.gamma == 1.0 else (1.0 - cfg.gamma**steps) / (1.0 - cfg.gamma))
        return reward

    def _before_training(self, env: gym.Env) -> None:
        if env.observation_space != self.observation_space or env.action_space != self.action_space:
            raise ValueError(
                f"the environment's spaces {env.observation_space}, {env.action_space} differ from the agent's "
                f"{self.observation_space}, {self.action_space}"
            )
        if not hasattr(self, "values_"):
            self._initialise()

    def _run_trial(self, env: gym.Env, reset_seed: int, options: dict[str, Any] | None) -> TrialOutcome:
        cfg = self.config
        states, values, actions, rng = self.states_, self.values_, self.actions_, self.rng_
        obs, _ = env.reset(seed=reset_seed, options=options)
        s = self._check_observation(obs)
        state = states.classify(s)
        macro = actions.choose(values, states, state, s, rng, explore=True)
        steps, env_return = 0, 0.0
        transitions: list[MacroTransition] = []
        returns_wanted = bool(set(RETURN_POLICIES) & set(cfg.split_by))
        unscaled = self._known_scales() is None and isinstance(states, SegmentedStates)
        unnoised = cfg.noise_aware and self.noise_ is None and isinstance(states, SegmentedStates)
        lost = self._lost()
        moves: list[np.ndarray] = []
        outputs: list[np.ndarray] = [s]
        changed: list[bool] = []
        trial_data: list[list[int]] = []
        credited: list[int] = []
        while True:
            primitive = actions.primitive(macro, s, rng)
            obs, reward, terminated, truncated, _ = env.step(primitive)
            s_next = self._check_observation(obs)
            steps += 1
            env_return += float(reward)
            macro.steps += 1
            index = states.observe(primitive, s, s_next, state)
            if index is not None:
                macro.data.append(index)
            next_state = states.classify(s_next)
            success = is_success(terminated, float(reward), cfg.success_when)
            done = terminated or truncated
            if unscaled:
                moves.append(s_next - s)
            if unnoised:
                outputs.append(s_next)
                changed.append(lost.changed(s, s_next))
            if self.trajectories_ is not None:
                self.trajectories_.record(
                    s, primitive, s_next, state, next_state, first=steps == 1, terminated=terminated, success=success, done=done
                )
            if next_state != macro.state or done or macro.steps >= cfg.max_macro_steps:
                reward = self._action_reward(success, terminated, macro.steps)
                self._q_update(macro.state, macro.action, reward, next_state, s_next, terminated, macro.steps)
                transitions.append(
                    MacroTransition(macro.start, macro.primitive, macro.target, reward, s_next, terminated, macro.steps)
                )
                if actions.learns_target(macro, s, s_next, next_state, done):
                    values.add_target(macro.state, next_state, macro.action)
                if cfg.reward_credit == "trial":
                    # Policy B credits every datum of the trial with its outcome, at its end.
                    credited.extend(macro.data)
                    if done:
                        states.end_action(credited, success)
                else:
                    states.end_action(macro.data, success)
                if returns_wanted:
                    trial_data.append(macro.data)
                    if done:
                        self._record_returns(trial_data, transitions)
                if done and unscaled:
                    self._resolve_scales(moves)
                if done and unnoised:
                    self._resolve_noise(outputs, changed)
                if done and isinstance(states, ReturnGrid):
                    states.end_trial(terminated, success)
                t = states.resegment(end_of_trial=done)
                if t is not None:
                    values.transfer(t)
                    next_state = states.classify(s_next)
                    if self.trajectories_ is not None:
                        self.trajectories_.invalidate()
                if done:
                    self._replay_after_trial(transitions)
                    if self.trajectories_ is not None:
                        self._plan()
                    return TrialOutcome(success, steps, env_return)
                macro = actions.choose(values, states, next_state, s_next, rng, explore=True,
                                       cut=self._moving_cut(macro, next_state, s_next))
            s, state = s_next, next_state

    # ------------------------------------------------------------------ acting
    def act(self, observation: Any, explore: bool = False) -> int:
        """The primitive to execute for an observation, following the learned macro actions.

        The agent remembers the action in progress and chooses a new one when the state changes
        (or the step cap is reached); call `reset_policy()` at the start of each episode.
        """
        self._require_fitted()
        s = self._check_observation(observation)
        state = self.states_.classify(s)
        macro = self._policy_macro
        if macro is None or macro.state != state or macro.steps >= self.config.max_macro_steps:
            cut = None if macro is None else self._moving_cut(macro, state, s)
            macro = self._policy_macro = self.actions_.choose(
                self.values_, self.states_, state, s, self.rng_, explore, cut=cut
            )
        macro.steps += 1
        return self.actions_.primitive(macro, s, self.rng_)

    def reset_policy(self) -> None:
        """Forget the action in progress (start of a new episode for `act`)."""
        self._policy_macro = None

    # ------------------------------------------------------------------ persistence
    @property
    def resumable(self) -> bool:  # type: ignore[override]
        """Over its own state space (the paper's segmentation or a `ReturnGrid`, not a given
        `states`): what `save` and checkpoints hold."""
        return self.states is None

    def save(self, path: str | Path) -> Path:
        """Save as plain data: `path/agent.json` (configuration, spaces, scalars) and `path/agent.npz`.

        Only an agent over its own state space (the paper's segmentation, or the `ReturnGrid` of
        `grid_after`) is saved: a model file rebuilds that.
        """
        arrays, document = self.learned_state()
        folder = Path(path)
        write_npz(folder / "agent.npz", arrays)
        write_json(folder / "agent.json", document)
        return folder

    def learned_state(self) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """What `save` writes: the arrays of `agent.npz` and the document of `agent.json`."""
        self._require_fitted()
        states = self.states_
        if isinstance(states, ReturnGrid) and self.states is None:
            arrays, segmentation_values = {**states.arrays(), "q": self.values_.q, "targets": self.values_.targets}, states.document()
        else:
            states = self._segmented()
            if type(states) is not SegmentedStates:
                raise TypeError(f"an ISSAgent over {type(states).__name__} is not saved: only its own state space is")
            segmentation_arrays, segmentation_values = states.segmentation.state_arrays()
            arrays = {**states.store.arrays(), **segmentation_arrays, "q": self.values_.q, "targets": self.values_.targets}
        if self.memory_ is not None:
            arrays.update(self.memory_.arrays())
        if self.trajectories_ is not None:
            arrays.update(self.trajectories_.arrays())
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
            "scales": None if self.scales_ is None else asdict(self.scales_),
            "noise": None if self.noise_ is None else self.noise_.tolist(),
        }
        return arrays, document

    def restore_learned_state(self, arrays: dict[str, np.ndarray], document: dict[str, Any]) -> None:
        """Take up a `learned_state` of an agent with this one's configuration and seed."""
        if ISSConfig.from_dict(document["config"]) != self.config or int(document["seed"]) != self.seed:
            raise ValueError("the saved state is of an ISSAgent with another configuration or seed")
        self._restore(document, arrays)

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
            config = ISSConfig.from_dict(document["config"])
            agent = cls(observation_space, action_space, config=config, seed=int(document["seed"]))
            agent._restore(document, arrays)
        except (KeyError, TypeError, IndexError) as exc:
            raise ValueError(f"{folder} holds an incomplete or inconsistent ISSAgent model: {exc!r}") from None
        return agent

    def _restore(self, document: dict[str, Any], arrays: dict[str, np.ndarray]) -> None:
        """Rebuild the learned state from saved arrays, checking that they fit together."""
        cfg = self.config
        n_states = int(document["segmentation"]["n_states"])
        self._initialise()
        self.rng_.bit_generator.state = document["rng_state"]
        if document.get("scales") is not None:
            self.scales_ = Scales(**document["scales"])
        if document.get("noise") is not None:
            self.noise_ = np.array(document["noise"], dtype=np.float64)
        if cfg.grid_after is not None:
            grid = self._return_grid()
            grid.restore(arrays, document["segmentation"])
            self.states_ = grid
        else:
            store = DataStore.from_arrays(arrays, self._weights(), self.n_primitives, self._in_use().eps, cfg.beta,
                                          cfg.max_data)
            states = self._segmented_states(store, self.rng_)
            states.segmentation.restore(arrays, document["segmentation"])
            self.states_ = states
        self.values_ = QValues.from_arrays(
            arrays["q"], arrays["targets"], self.n_primitives, cfg.initial_q, n_states, cfg.action_mode == "paper"
        )
        if cfg.replay_memory:
            self.memory_ = MacroMemory.from_arrays(arrays, cfg.replay_memory, self.observation_space.shape[0])
        if cfg.plan_memory:
            self.trajectories_ = TrajectoryMemory.from_arrays(arrays, cfg.plan_memory, self.observation_space.shape[0])
        self.trials_done_ = int(document["trials_done"])

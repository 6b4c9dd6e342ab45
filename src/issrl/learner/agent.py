"""The learner: Q-learning over macro actions, over a state space that learns (Takahashi, Asada & Hosoda, 1996).

Sections 2-4 of the paper, for any Gymnasium task with a 1-D Box observation (the sensor space)
and a Discrete action space (the action primitives). `ISSAgent` is one loop that joins three parts:

1. the **state space**, built from the configuration's strategy (`issrl.learner.states`): the
   paper's segmentation (4.1-4.2, `SegmentationConfig`), the grid from the returns
   (`ReturnGridConfig`) or a fixed grid (`FixedGridConfig`). It takes in every control step and
   tells the loop, with the count matrix T of section 4.4, when its states changed;
2. **action generation** (`ActionGenerator`, 4.3): an action is a sequence of primitives until the
   state changes; target states driven to by eq. 2 where the mode says so and every object is in
   view, else one primitive repeated;
3. the **values** (`QValues`): eq. 1 once per action, with the configuration's rewards
   (`issrl.learner.rewards`); after each re-segmentation the new states' values are the
   count-weighted mix of the old (eq. 3, 4).

The task's facts (the goal, the norm's weights, the time step, the lost objects) are given apart
from the learner's settings (`TaskFacts`), so a named learner means the same on every task.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from issrl.learner.action_generation import ActionGenerator, Macro
from issrl.learner.config import ISSConfig
from issrl.learner.facts import TaskFacts
from issrl.learner.norm import Norm
from issrl.learner.rewards import action_returns
from issrl.learner.states import BuildContext, FinishedTrial, StateSpace
from issrl.learner.values import MacroTransition, QValues, replay
from issrl.persistence import read_json, read_npz, write_json, write_npz
from issrl.trials import TrialLearner, TrialOutcome, is_success

__all__ = ["FORMAT", "ISSAgent"]

FORMAT = "issrl.ISSAgent/3"
"""Tag written into every saved model; a file without it is refused (version 2 models, saved before
the learner's settings were split by part, held one flat configuration)."""


_DAMAGED = (KeyError, TypeError, IndexError, AttributeError)
"""What reading a saved document whose parts are missing or of the wrong kind raises."""


class ISSAgent(TrialLearner):
    """Incremental state space segmentation with Q-learning (the paper's method).

    Args:
        observation_space: a 1-D `Box` (the sensor space).
        action_space: a `Discrete` space (the action primitives).
        config: the learner's settings (`ISSConfig`; None: its defaults, the named learner `iss`).
        task: the task's facts (`TaskFacts`; None: a goal is any termination, the norm's weights
            from the observation space's bounds or, where one is missing, from the first trial's
            data (`issrl.learner.norm`), one control step per time unit, nothing lost).
        seed: seed of the agent's one random generator (and of each trial's environment reset).

    Learned state (set by `train`): `states_` (the state space), `values_` (`q_`: columns
    0..n_primitives-1 are primitives, column n_primitives + j the target state j; `targets_`:
    which targets each state offers), `actions_`, `trials_done_` and `rng_`.
    """

    def __init__(
        self,
        observation_space: gym.Space,
        action_space: gym.Space,
        *,
        config: ISSConfig | None = None,
        task: TaskFacts | None = None,
        seed: int = 0,
    ) -> None:
        if not isinstance(observation_space, spaces.Box) or len(observation_space.shape) != 1:
            raise TypeError(f"observation_space must be a 1-D gymnasium.spaces.Box, got {observation_space!r}")
        if not isinstance(action_space, spaces.Discrete):
            raise TypeError(f"action_space must be gymnasium.spaces.Discrete, got {action_space!r}")
        if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
            raise ValueError(f"seed={seed!r} must be a non-negative integer")
        if config is not None and not isinstance(config, ISSConfig):
            raise TypeError(f"config must be an ISSConfig, got {config!r}")
        if task is not None and not isinstance(task, TaskFacts):
            raise TypeError(f"task must be a TaskFacts, got {task!r}")
        self.observation_space = observation_space
        self.action_space = action_space
        self.config = config if config is not None else ISSConfig()
        self.task = task if task is not None else TaskFacts()
        self.seed = seed
        self.task.check_dim(observation_space.shape[0])
        self.trials_done_ = 0

    # ------------------------------------------------------------------ set-up
    @property
    def n_primitives(self) -> int:
        return int(self.action_space.n)

    def _initialise(self) -> None:
        cfg = self.config
        self.rng_ = np.random.default_rng(self.seed)
        box = self.observation_space
        self.norm_ = Norm.for_space(self.task.feature_weights, box.low, box.high)
        context = BuildContext(
            dim=box.shape[0], n_primitives=self.n_primitives, norm=self.norm_,
            facts=self.task, rewards=cfg.values.rewards, rng=self.rng_, models_read=cfg.actions.mode == "paper",
        )
        self.states_: StateSpace = cfg.states.build(context)
        self.values_ = QValues(self.states_.n_states, self.n_primitives, cfg.values.initial_q, cfg.actions.mode == "paper",
                               track_tried=cfg.values.untried_first)
        self.actions_ = ActionGenerator(cfg.actions, self.n_primitives, self.task.lost, self.norm_)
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

    def classify(self, observation: Any) -> int:
        """The state of an observation."""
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
        values = self.config.values
        next_value = self.values_.best(next_state, self.actions_.columns(self.values_, next_state, s_next))
        self.values_.update(state, action, reward, next_value, values.alpha, values.rewards.discount(steps), terminal)

    def _before_training(self, env: gym.Env) -> None:
        if env.observation_space != self.observation_space or env.action_space != self.action_space:
            raise ValueError(
                f"the environment's spaces {env.observation_space}, {env.action_space} differ from the agent's "
                f"{self.observation_space}, {self.action_space}"
            )
        if not hasattr(self, "values_"):
            self._initialise()
        self.success_rule_ = self.task.success_rule(env)

    def _run_trial(self, env: gym.Env, reset_seed: int, options: dict[str, Any] | None) -> TrialOutcome:
        cfg = self.config
        rewards = cfg.values.rewards
        states, values, actions, rng = self.states_, self.values_, self.actions_, self.rng_
        obs, _ = env.reset(seed=reset_seed, options=options)
        s = self._check_observation(obs)
        seen = None if self.norm_.complete else [s]  # the trial's observations, while the norm needs them
        state = states.classify(s)
        macro = actions.choose(values, states, state, s, rng, explore=True)
        steps, env_return = 0, 0.0
        transitions: list[MacroTransition] = []
        trial_data: list[list[int]] = []
        earned: list[float] = []  # every control step's reward from the environment
        stored_at: list[tuple[int, int]] = []  # (datum, control step) of each stored step
        while True:
            primitive = actions.primitive(macro, s, rng)
            obs, reward, terminated, truncated, _ = env.step(primitive)
            s_next = self._check_observation(obs)
            if seen is not None:
                seen.append(s_next)
            steps += 1
            env_return += float(reward)
            macro.steps += 1
            macro.earned.append(float(reward))
            earned.append(float(reward))
            values.see_reward(float(reward), rewards, terminated)
            index = states.observe(primitive, s, s_next, state)
            if index is not None:
                macro.data.append(index)
                stored_at.append((index, steps - 1))
            next_state = states.classify(s_next)
            success = is_success(terminated, truncated, float(reward), env_return, self.success_rule_)
            done = terminated or truncated
            if done or actions.ended(macro, next_state):
                reward = rewards.reward(success, terminated, macro.earned)
                self._q_update(macro.state, macro.action, reward, next_state, s_next, terminated, macro.steps)
                transitions.append(
                    MacroTransition(macro.start, macro.primitive, macro.target, reward, s_next, terminated, macro.steps)
                )
                trial_data.append(macro.data)
                actions.learn_target(values, macro, s, s_next, next_state, done)
                states.end_action(macro.data, success)
                if done:
                    if seen is not None and self.norm_.learn(seen):
                        states.reweigh()
                    returns = action_returns([t.reward for t in transitions],
                                             [rewards.discount(t.steps) for t in transitions], terminated)
                    from_step = action_returns(earned, [rewards.discount(1)] * len(earned), terminated)
                    states.end_trial(FinishedTrial(trial_data, returns, terminated, success,
                                                   [(i, from_step[k]) for i, k in stored_at],
                                                   values.optimism is not None))
                t = states.resegment(end_of_trial=done)
                if t is not None:
                    values.transfer(t)
                    _retry(states, values)
                    next_state = states.classify(s_next)
                if done:
                    if cfg.values.replay_backward:
                        replay(transitions[::-1], states, values, self._q_update)
                    return TrialOutcome(success, steps, env_return)
                macro = actions.choose(values, states, next_state, s_next, rng, explore=True, previous=macro)
            s, state = s_next, next_state

    # ------------------------------------------------------------------ acting
    def act(self, observation: Any, explore: bool = False) -> int:
        """The primitive to execute for an observation, following the learned macro actions.

        The agent remembers the action in progress and chooses a new one when the state changes
        (or the step cap is reached); call `reset_policy()` at the start of each episode.
        """
        self._require_fitted()
        primitive, self._policy_macro = self._next_primitive(self._check_observation(observation),
                                                             self._policy_macro, explore)
        return primitive

    def reset_policy(self) -> None:
        """Forget the action in progress (start of a new episode for `act`)."""
        self._policy_macro = None

    def predict(
        self,
        observation: Any,
        state: tuple[Macro | None, ...] | None = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, tuple[Macro | None, ...]]:
        """The primitives for one observation or a batch (a row per environment), in
        Stable-Baselines3's convention (`BaseAlgorithm.predict`): its `evaluate_policy` runs on
        the agent.

        The recurrent state is the action in progress of each environment: pass back the `state`
        returned, and `episode_start` (a flag per environment, True where an episode began; None:
        no episode began unless `state` is None). `deterministic=False` explores as training does.
        Ties between equal values are broken by the agent's generator, as in `act`.

        Returns:
            (actions, state): an integer array of one action per row (0-d for one observation) and
            the state to pass back.
        """
        self._require_fitted()
        rows = np.asarray(observation, dtype=np.float64)
        single = rows.shape == self.observation_space.shape
        rows = rows.reshape(1, -1) if single else rows
        if rows.ndim != 2 or rows.shape[1:] != self.observation_space.shape:
            raise ValueError(f"observation has shape {np.shape(observation)}, expected {self.observation_space.shape} "
                             f"or (n_envs, {self.observation_space.shape[0]})")
        macros = list(state) if state is not None else [None] * len(rows)
        starts = np.zeros(len(rows), dtype=bool) if episode_start is None else np.asarray(episode_start, dtype=bool)
        if len(macros) != len(rows) or starts.shape != (len(rows),):
            raise ValueError(f"state has {len(macros)} entries and episode_start shape {starts.shape}, "
                             f"the observation {len(rows)} rows")
        actions = np.empty(len(rows), dtype=np.int64)
        for i, row in enumerate(rows):
            actions[i], macros[i] = self._next_primitive(self._check_observation(row),
                                                          None if starts[i] else macros[i], not deterministic)
        return (actions.reshape(()) if single else actions), tuple(macros)

    def _next_primitive(self, s: np.ndarray, macro: Macro | None, explore: bool) -> tuple[int, Macro]:
        """The next primitive of the action in progress `macro` at `s`, choosing a new action when
        there is none or it ended (the state changed or the step cap was reached)."""
        state = self.states_.classify(s)
        if macro is None or self.actions_.ended(macro, state):
            macro = self.actions_.choose(self.values_, self.states_, state, s, self.rng_, explore, previous=macro)
        macro.steps += 1
        return self.actions_.primitive(macro, s, self.rng_), macro

    # ------------------------------------------------------------------ persistence
    @property
    def resumable(self) -> bool:  # type: ignore[override]
        """Whether a model file rebuilds its state space (not over a fixed grid given as an object):
        what `save` and checkpoints hold."""
        return self.config.states.saved

    def save(self, path: str | Path) -> Path:
        """Save as plain data: `path/agent.json` (configuration, task, spaces, scalars) and `path/agent.npz`."""
        arrays, document = self.learned_state()
        folder = Path(path)
        write_npz(folder / "agent.npz", arrays)
        write_json(folder / "agent.json", document)
        return folder

    def learned_state(self) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """What `save` writes: the arrays of `agent.npz` and the document of `agent.json`."""
        self._require_fitted()
        state_arrays, states_document = self.states_.state_arrays()
        arrays = {**state_arrays, **self.values_.arrays()}
        box = self.observation_space
        document = {
            "format": FORMAT,
            "seed": self.seed,
            "config": self.config.to_dict(),
            "task": self.task.to_dict(),
            "observation_space": {"low": box.low.tolist(), "high": box.high.tolist(), "dtype": str(box.dtype)},
            "action_space": {"n": self.n_primitives},
            "trials_done": self.trials_done_,
            "rng_state": self.rng_.bit_generator.state,
            "norm": self.norm_.to_dict(),
            "states": states_document,
        }
        return arrays, document

    def restore_learned_state(self, arrays: dict[str, np.ndarray], document: dict[str, Any]) -> None:
        """Take up a `learned_state` of an agent with this one's configuration, task and seed; a
        document or arrays that do not fit raise a ValueError."""
        try:
            if not isinstance(document, dict) or document.get("format") != FORMAT:
                raise ValueError(f"the saved state is not an ISSAgent's (format tag {FORMAT!r} missing)")
            if (ISSConfig.from_dict(document["config"]) != self.config
                    or TaskFacts.from_dict(document["task"]) != self.task or int(document["seed"]) != self.seed):
                raise ValueError("the saved state is of an ISSAgent with another configuration, task or seed")
            self._restore(document, arrays)
        except _DAMAGED as exc:
            raise ValueError(f"the saved ISSAgent state is incomplete or inconsistent: {exc!r}") from None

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
            agent = cls(observation_space, action_space, config=ISSConfig.from_dict(document["config"]),
                        task=TaskFacts.from_dict(document["task"]), seed=int(document["seed"]))
            agent._restore(document, arrays)
        except _DAMAGED as exc:
            raise ValueError(f"{folder} holds an incomplete or inconsistent ISSAgent model: {exc!r}") from None
        return agent

    def _restore(self, document: dict[str, Any], arrays: dict[str, np.ndarray]) -> None:
        """Rebuild the learned state from saved arrays, checking that they fit together."""
        cfg = self.config
        self._initialise()
        self.rng_.bit_generator.state = document["rng_state"]
        if "norm" in document:  # a model saved before the norm could come from the data has the bounds'
            self.norm_.restore(document["norm"])
        self.states_.restore(arrays, document["states"])
        self.values_ = QValues.from_arrays(arrays, self.n_primitives, cfg.values.initial_q, self.states_.n_states,
                                           cfg.actions.mode == "paper", track_tried=cfg.values.untried_first)
        self.trials_done_ = int(document["trials_done"])


import os as _os


def _retry(states, values) -> None:
    """Probe (ISS_TIE_RETRY=1): after a tie split, on each side where the primitive the tie
    favours is not the greedy one, that primitive is made unknown again, so it is tried."""
    seg = getattr(states, "segmentation", None)
    if seg is None or not getattr(seg, "tie_favours", None):
        return
    favours, seg.tie_favours = seg.tie_favours, []
    if _os.environ.get("ISS_TIE_RETRY") != "1" or values.uses is None:
        return
    mode = _os.environ.get("ISS_TIE_RETRY_MODE", "all")
    for parent, child, b, a in favours:
        if mode == "later" and values.n_states <= 2:
            continue
        for side, fav in ((child, a), (parent, b)):
            q = values.q[side, : values.n_primitives]
            if q[fav] < q.max():
                values.uses[side, fav] = 0

"""The tasks and agents of `issrl compare`, with the settings each agent uses on each task.

Tasks: the soccer task from the `easy`, `paper` and `wide` starts (1,500 trials, success = a
goal), the real-robot condition of section 7 from the `easy` and `paper` starts (the paper's 72
trials), gymnasium's MountainCar-v0 and Acrobot-v1 (500 episodes, success = reaching the goal;
measured also by the registry's reward threshold) and CartPole-v1 (500 episodes, success = a
return of the registry's 475), to show that the method is not tuned to one task; and any other
registered Gymnasium id with a 1-D `Box` observation and `Discrete` actions (`compare_task`), its
success the registry's reward threshold where it has one, else a termination.

Agents: the named learners (`issrl.learner.LEARNERS`), each the same configuration on every task
with that task's facts (`CompareTask.facts`), and the baselines of `issrl.baselines`: `grid319`
and `uniform` (the learner's own macro actions and values over a fixed grid), `tilecoding`, `fqi`
(fitted Q iteration with extremely randomised trees), `dqn`, and the two references that learn
nothing: `scripted` (the soccer task's ceiling, from the ground truth) and `reactive` (the reactive
ceiling: the hand-written shooter on the five features). Every agent of a task meets the same
starts on the same seed (`issrl.seeding`).
"""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

import issrl
from issrl.baselines import (
    SOCCER_UNIFORM_BOUNDS, FittedQAgent, Grid319, ReactiveAgent, SarsaLambdaAgent, ScriptedAgent, TileCoder, UniformGrid,
)
from issrl.experiments.config import DEFAULT_LEARNER, default_learner
from issrl.learner import (
    LEARNERS, ActionsConfig, FixedGridConfig, ISSAgent, ISSConfig, PaperRewards, TaskFacts, ValuesConfig, named_learner,
)
from issrl.learner.norm import bounds_weights
from issrl.learner.states import Partition
from issrl.presets import END_WINDOW, REAL_ROBOT_TRIALS, task_facts
from issrl.trials import return_rule

__all__ = ["AGENTS", "TASKS", "CompareTask", "build_learner", "check_agents", "compare_task", "grid_learner", "run_setup"]


@dataclass(frozen=True)
class CompareTask:
    """One task of the comparison."""

    name: str
    env_id: str
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    trials: int = 1500
    """The default trial (episode) budget."""
    agents: tuple[str, ...] = ()
    """The agents that run on this task, in table order."""
    success_when: str = "positive_reward"
    reward_threshold: float | None = None
    """The registry's reward threshold: "solved" when the mean return over `threshold_window`
    consecutive episodes reaches it (None: the task has none)."""
    threshold_window: int = 100
    end_window: int = END_WINDOW["simulation"]
    """Trials at the end over which the end success rate is measured."""
    condition: str = "simulation"
    """The soccer task's condition (`issrl.presets.CONDITIONS`), whose time step the learner uses."""
    default_learner: str = DEFAULT_LEARNER
    """The learner's default configuration on this task: the one a table's headline is about."""

    @property
    def is_soccer(self) -> bool:
        return self.env_id in (issrl.SOCCER_ENV_ID, issrl.SOCCER_REAL_ENV_ID)

    @property
    def facts(self) -> TaskFacts:
        """What the learner is told of the task: the soccer task's facts in its condition
        (`issrl.presets.task_facts`), else only its rule of success."""
        return task_facts(self.condition) if self.is_soccer else TaskFacts(success_when=self.success_when)

    def make_env(self) -> gym.Env:
        return gym.make(self.env_id, **self.env_kwargs)


_SOCCER_AGENTS = (*LEARNERS, "grid319", "uniform", "tilecoding", "fqi", "dqn", "ppo", "reactive", "scripted")
_GYM_AGENTS = (*LEARNERS, "tilecoding", "fqi", "dqn", "ppo")


def _gym_task(env_id: str, success_when: str | None = None, **measures: Any) -> CompareTask:
    """A Gymnasium task: 500 episodes; success by `success_when`, else the registry's reward
    threshold where it has one, else a termination; `measures` over the registry's threshold."""
    threshold = gym.spec(env_id).reward_threshold
    if success_when is None:
        success_when = "terminated" if threshold is None else return_rule(threshold)
    return CompareTask(**{
        "name": env_id, "env_id": env_id, "trials": 500, "agents": _GYM_AGENTS, "success_when": success_when,
        "reward_threshold": threshold, "end_window": 100, "default_learner": "iss", **measures,
    })


def _real_robot_task(start: str) -> CompareTask:
    return CompareTask(f"soccer-real-{start}", issrl.SOCCER_REAL_ENV_ID, {"start": start}, trials=REAL_ROBOT_TRIALS,
                       agents=_SOCCER_AGENTS, end_window=END_WINDOW["real-robot"], condition="real-robot",
                       default_learner=default_learner("real-robot"))


TASKS: dict[str, CompareTask] = {
    "soccer-easy": CompareTask("soccer-easy", issrl.SOCCER_ENV_ID, {"start": "easy"}, agents=_SOCCER_AGENTS),
    "soccer-paper": CompareTask("soccer-paper", issrl.SOCCER_ENV_ID, {"start": "paper"}, agents=_SOCCER_AGENTS),
    "soccer-wide": CompareTask("soccer-wide", issrl.SOCCER_ENV_ID, {"start": "wide"}, agents=_SOCCER_AGENTS),
    # Section 7's experiment: the real-robot condition for the paper's 72 trials, judged over the
    # last 20 (`--trials 300` for the longer curve).
    "soccer-real-easy": _real_robot_task("easy"),
    "soccer-real-paper": _real_robot_task("paper"),
    "MountainCar-v0": _gym_task("MountainCar-v0", "terminated"),
    "Acrobot-v1": _gym_task("Acrobot-v1", "terminated"),
    # Solved at the registry's 475; learning speed measured by CartPole-v0's mark, a mean of 195
    # over 20 episodes.
    "CartPole-v1": _gym_task("CartPole-v1", reward_threshold=195.0, threshold_window=20),
}
"""The comparison's documented tasks by name (`compare_task` takes any registered Gymnasium id too)."""


def compare_task(name: str) -> CompareTask:
    """The task `name`: one of `TASKS`, else a registered Gymnasium id with a 1-D `Box` observation
    and `Discrete` actions (`_gym_task`); anything else is a ValueError naming it."""
    if name in TASKS:
        return TASKS[name]
    try:
        env = gym.make(name)
    except gym.error.Error as exc:  # not registered, deprecated, or its extra not installed
        raise ValueError(f"task {name!r} cannot be made: it is not one of {list(TASKS)}, and Gymnasium says: {exc}") from None
    observation, action = env.observation_space, env.action_space
    env.close()
    if not isinstance(observation, gym.spaces.Box) or len(observation.shape) != 1:
        raise ValueError(f"task {name!r} observes {observation}: the learner takes a 1-D Box")
    if not isinstance(action, gym.spaces.Discrete):
        raise ValueError(f"task {name!r} acts in {action}: the learner takes Discrete actions")
    return _gym_task(name)


AGENTS = tuple(dict.fromkeys(_SOCCER_AGENTS + _GYM_AGENTS))
"""Every agent name `issrl compare` knows."""

_OBSERVED_EPISODES = 20
"""Random-action episodes whose observations bound the tiles of a task with no bounds of its own."""

_GYM_TILES: dict[str, dict[str, Any]] = {
    # Sutton & Barto's MountainCar: 8 tilings of 8 x 8 tiles, alpha 0.5 / 8, lambda 0.9,
    # greedy actions (zero weights are optimistic for rewards of -1 a step).
    "MountainCar-v0": {"tiles": 8, "shrunk_features": (), "shrink": 1.0},
    # Acrobot's angular velocities are bounded by 4 pi and 9 pi rad/s and rarely come near:
    # the tiles span half of those bounds.
    "Acrobot-v1": {"tiles": 4, "shrunk_features": (4, 5), "shrink": 0.5},
}


_GYM_SARSA: dict[str, dict[str, Any]] = {
    # Greedy, undiscounted: zero weights are optimistic for rewards of -1 a step (Sutton & Barto).
    "MountainCar-v0": {"gamma": 1.0, "epsilon": 0.0},
    "Acrobot-v1": {"gamma": 1.0, "epsilon": 0.0},
}
"""Sarsa(lambda)'s settings on the gym tasks that name them; any other takes its defaults."""


def _soccer_tile_coder() -> TileCoder:
    low, high = SOCCER_UNIFORM_BOUNDS
    return TileCoder(low, high, tiles=5, tilings=8)


def _gym_tile_coder(task: CompareTask, env: gym.Env) -> TileCoder:
    """The tiles of a gym task: 8 tilings of its own tiles (`_GYM_TILES`; else 8 a feature) over
    the space's bounds or, where it has none (`issrl.learner.norm.bounds_weights`), over the range
    of `_OBSERVED_EPISODES` random-action episodes widened by a tenth each way."""
    settings = _GYM_TILES.get(task.env_id, {"tiles": 8, "shrunk_features": (), "shrink": 1.0})
    low, high = env.observation_space.low.astype(np.float64), env.observation_space.high.astype(np.float64)
    if bounds_weights(low, high) is None:
        low, high = _observed_range(task.env_id)
        margin = 0.1 * np.maximum(high - low, 1e-6)
        low, high = low - margin, high + margin
    shrunk = list(settings["shrunk_features"])
    low[shrunk], high[shrunk] = low[shrunk] * settings["shrink"], high[shrunk] * settings["shrink"]
    return TileCoder(low, high, tiles=settings["tiles"], tilings=8)


@functools.cache
def _observed_range(env_id: str) -> tuple[np.ndarray, np.ndarray]:
    """Each feature's lowest and highest value over `_OBSERVED_EPISODES` episodes of uniformly
    random actions on a task's own environment (seeded: the same range for every run, found once
    however often a run's setup is built). The arrays are read-only: the cache shares them."""
    env = gym.make(env_id)
    rng = np.random.default_rng(0)
    seen = []
    for episode in range(_OBSERVED_EPISODES):
        observation, _ = env.reset(seed=episode)
        seen.append(observation)
        done = False
        while not done:
            observation, _, terminated, truncated, _ = env.step(int(rng.integers(env.action_space.n)))
            seen.append(observation)
            done = terminated or truncated
    env.close()
    rows = np.asarray(seen, dtype=np.float64)
    low, high = rows.min(axis=0), rows.max(axis=0)
    low.flags.writeable = high.flags.writeable = False
    return low, high


def grid_learner(partition: Partition) -> ISSConfig:
    """The tabular baselines' learner: the learner's own macro actions and eq. 1 over a fixed
    `partition`, with section 6's rewards, the soccer task's failure reward, gamma 0.95, 10 %
    random actions and one update per action."""
    return ISSConfig(
        states=FixedGridConfig(partition),
        values=ValuesConfig(rewards=PaperRewards(gamma=0.95, failure=-1.0), replay_backward=False),
        actions=ActionsConfig(mode="primitive", epsilon=0.1),
    )


def check_agents(task: CompareTask, agents: tuple[str, ...]) -> None:
    """Refuse an agent unknown to the task, naming the ones it offers."""
    unknown = [a for a in agents if a not in task.agents]
    if unknown:
        raise ValueError(f"agent(s) {unknown} do not run on {task.name}; it offers {list(task.agents)}")


def build_learner(agent: str, task: CompareTask, env: gym.Env, seed: int) -> Any:
    """The learner `agent` for `task` on `env`, seeded: anything with `train(env, trials)`."""
    make, _, _ = _recipe(agent, task, env)
    return make(seed)


def run_setup(agent: str, task: CompareTask, env: gym.Env) -> dict[str, Any]:
    """What one run of `agent` on `task` is, as plain JSON data: the task's environment and rule of
    success, and the learner's class with every setting it is built with (the constructor's
    defaults included), so that a result file says what produced it and a rerun can tell when
    the same agent name now means other settings. The seed and the trial budget are not in it."""
    _, learner, _ = _recipe(agent, task, env)
    return _plain({
        "task": {"env_id": task.env_id, "env_kwargs": task.env_kwargs, "success_when": task.success_when,
                 "condition": task.condition},
        "agent": agent,
        "learner": learner,
    })


def setting_defaults(agent: str, task: CompareTask, env: gym.Env) -> dict[str, Any]:
    """What each of `run_setup`'s learner settings is when nothing sets it, in the same shape
    (`{"learner": ...}`): the learner configuration's and the constructors' defaults. A setting
    that a result file does not record was added after the file was written, and the options the
    project adds keep the earlier behaviour at their defaults (`tests/test_behaviour_unchanged.py`),
    so a file that lacks a setting now at its default was made as the agent is built now."""
    _, learner, built_by = _recipe(agent, task, env)
    if built_by is ISSConfig:
        return _plain({"learner": {**learner, "config": ISSConfig().to_dict(), "task": TaskFacts().to_dict()}})
    return _plain({"learner": {**learner, **_settings(built_by)}})


def _plain(value: Any) -> Any:
    """`value` as JSON data: tuples and arrays as lists, numpy scalars as Python numbers."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    return value


def _settings(cls: type, **given: Any) -> dict[str, Any]:
    """`cls`'s keyword settings as it is built: the given ones over its constructor's defaults."""
    bound = inspect.signature(cls).bind_partial(**given)
    bound.apply_defaults()
    return {"class": cls.__name__, **{k: v for k, v in bound.arguments.items() if k not in _NOT_SETTINGS}}


_NOT_SETTINGS = ("seed", "env", "observation_space", "action_space", "coder")


def _recipe(agent: str, task: CompareTask, env: gym.Env) -> tuple[Callable[[int], Any], dict[str, Any], type]:
    """How to build `agent` for `task` on `env` from a seed, the learner's settings (`run_setup`),
    and the class whose defaults those settings take when nothing sets them (`setting_defaults`:
    `ISSConfig` for the learner's configuration, else the learner's own constructor)."""
    check_agents(task, (agent,))
    spaces = (env.observation_space, env.action_space)
    if agent in LEARNERS or agent in ("grid319", "uniform"):
        if agent in LEARNERS:
            config = named_learner(agent)
        else:
            config = grid_learner(Grid319() if agent == "grid319" else UniformGrid(*SOCCER_UNIFORM_BOUNDS, bins=5))
        facts = task.facts
        settings = {"class": "ISSAgent", "config": config.to_dict(), "task": facts.to_dict()}
        return (lambda seed: ISSAgent(*spaces, config=config, task=facts, seed=seed)), settings, ISSConfig
    if agent == "tilecoding":
        coder = _soccer_tile_coder() if task.is_soccer else _gym_tile_coder(task, env)
        given = ({"failure_reward": -1.0} if task.is_soccer
                 else {**_GYM_SARSA.get(task.env_id, {}), "success_when": task.success_when})
        settings = {**_settings(SarsaLambdaAgent, **given),
                    "coder": {"low": coder.low, "high": coder.high, "tiles": coder.tiles, "tilings": coder.tilings}}
        return (lambda seed: SarsaLambdaAgent(coder, env.action_space, seed=seed, **given)), settings, SarsaLambdaAgent
    if agent == "fqi":
        given = {"failure_reward": -1.0} if task.is_soccer else {"success_when": task.success_when}
        return (lambda seed: FittedQAgent(*spaces, seed=seed, **given)), _settings(FittedQAgent, **given), FittedQAgent
    if agent == "dqn":
        from issrl.baselines.dqn import DQN_HYPERPARAMETERS, SOCCER_DQN, DQNAgent

        given = (dict(SOCCER_DQN) if task.is_soccer
                 else {"success_when": task.success_when, **DQN_HYPERPARAMETERS.get(task.env_id, {})})
        return (lambda seed: DQNAgent(env, seed=seed, **given)), _settings(DQNAgent, **given), DQNAgent
    if agent == "ppo":
        from issrl.baselines.ppo import PPOAgent

        given = {"failure_reward": -1.0} if task.is_soccer else {"success_when": task.success_when}
        return (lambda seed: PPOAgent(env, seed=seed, **given)), _settings(PPOAgent, **given), PPOAgent
    controller = ReactiveAgent if agent == "reactive" else ScriptedAgent
    return controller, _settings(controller), controller

"""The tasks and agents of `issrl compare`, with the settings each agent uses on each task.

Tasks: the soccer task from the `easy`, `paper` and `wide` starts (1,500 trials, success = a
goal), the real-robot condition of section 7 from the `easy` and `paper` starts (the paper's 72
trials), and gymnasium's MountainCar-v0 and Acrobot-v1 (500 episodes, success = reaching the goal; measured
also by the registry's reward threshold), to show that the method is not tuned to one task.

Agents: the learner's named configurations (`issrl.experiments.config.LEARNERS`: `iss-faithful`,
the paper as written, and the options beyond it; on the gymnasium tasks `GYM_LEARNERS`: `iss`,
the defaults, in primitive mode since they have no objects to lose, and `iss-ab`, the paper's two split
policies alone), and the baselines of
`issrl.baselines`: `grid319`, `uniform`, `tilecoding`, `fqi` (fitted Q iteration with extremely
randomised trees), `dqn`, and the two references that learn
nothing: `scripted` (the soccer task's ceiling, from the ground truth) and `reactive` (the reactive
ceiling: the hand-written shooter on the five features). Every agent of a task meets the same
starts on the same seed (`issrl.seeding`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

import issrl
from issrl.agent import ISSAgent
from issrl.baselines import (
    SOCCER_UNIFORM_BOUNDS, FittedQAgent, Grid319, ReactiveAgent, SarsaLambdaAgent, ScriptedAgent, TileCoder, UniformGrid,
)
from issrl.experiments.config import DEFAULT_LEARNER, LEARNERS, ShootConfig
from issrl.learner import FixedStates, ISSConfig

__all__ = ["AGENTS", "GYM_LEARNERS", "TASKS", "CompareTask", "build_learner", "check_agents"]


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
    end_window: int = 200
    """Trials at the end over which the end success rate is measured."""
    condition: str = "simulation"
    """The soccer task's condition (`issrl.presets.CONDITIONS`), whose time step the learner uses."""
    default_learner: str = DEFAULT_LEARNER
    """The learner's default configuration on this task: the one a table's headline is about."""

    @property
    def is_soccer(self) -> bool:
        return self.env_id in (issrl.SOCCER_ENV_ID, issrl.SOCCER_REAL_ENV_ID)

    def make_env(self) -> gym.Env:
        return gym.make(self.env_id, **self.env_kwargs)


_SOCCER_AGENTS = (*LEARNERS, "grid319", "uniform", "tilecoding", "fqi", "dqn", "reactive", "scripted")
GYM_LEARNERS: dict[str, dict[str, Any]] = {
    # The learner's defaults, with no setting for the task: the thresholds follow its data, and
    # beside policies A and B the value split (U-Tree's test on the returns that followed a
    # primitive, at p 0.01) splits states, and each trial is replayed backwards through eq. 1.
    "iss": {},
    # The defaults before the value split and backward replay: the paper's two split policies and
    # one update per action (README, "MountainCar-v0 and Acrobot-v1 with no settings").
    "iss-ab": {"split_by": ("prediction", "reward"), "replay_backward": False},
}
"""Named configurations of the learner on the gymnasium tasks, each over `ISSConfig`'s defaults."""

_GYM_AGENTS = (*GYM_LEARNERS, "tilecoding", "fqi", "dqn")


def _gym_task(env_id: str) -> CompareTask:
    threshold = gym.spec(env_id).reward_threshold
    return CompareTask(
        name=env_id, env_id=env_id, trials=500, agents=_GYM_AGENTS, success_when="terminated",
        reward_threshold=threshold, end_window=100, default_learner="iss",
    )


TASKS: dict[str, CompareTask] = {
    "soccer-easy": CompareTask("soccer-easy", issrl.SOCCER_ENV_ID, {"start": "easy"}, agents=_SOCCER_AGENTS),
    "soccer-paper": CompareTask("soccer-paper", issrl.SOCCER_ENV_ID, {"start": "paper"}, agents=_SOCCER_AGENTS),
    "soccer-wide": CompareTask("soccer-wide", issrl.SOCCER_ENV_ID, {"start": "wide"}, agents=_SOCCER_AGENTS),
    # Section 7's experiment: the real-robot condition for the paper's 72 trials, judged over the
    # last 20 (`--trials 300` for the longer curve).
    "soccer-real-easy": CompareTask("soccer-real-easy", issrl.SOCCER_REAL_ENV_ID, {"start": "easy"}, trials=72,
                                    agents=_SOCCER_AGENTS, end_window=20, condition="real-robot"),
    "soccer-real-paper": CompareTask("soccer-real-paper", issrl.SOCCER_REAL_ENV_ID, {"start": "paper"}, trials=72,
                                     agents=_SOCCER_AGENTS, end_window=20, condition="real-robot"),
    "MountainCar-v0": _gym_task("MountainCar-v0"),
    "Acrobot-v1": _gym_task("Acrobot-v1"),
}
"""The comparison's tasks by name."""

AGENTS = tuple(dict.fromkeys(_SOCCER_AGENTS + _GYM_AGENTS))
"""Every agent name `issrl compare` knows."""

_GYM_TILES: dict[str, dict[str, Any]] = {
    # Sutton & Barto's MountainCar: 8 tilings of 8 x 8 tiles, alpha 0.5 / 8, lambda 0.9,
    # greedy actions (zero weights are optimistic for rewards of -1 a step).
    "MountainCar-v0": {"tiles": 8, "shrunk_features": (), "shrink": 1.0},
    # Acrobot's angular velocities are bounded by 4 pi and 9 pi rad/s and rarely come near:
    # the tiles span half of those bounds.
    "Acrobot-v1": {"tiles": 4, "shrunk_features": (4, 5), "shrink": 0.5},
}


def _soccer_tile_coder() -> TileCoder:
    low, high = SOCCER_UNIFORM_BOUNDS
    return TileCoder(low, high, tiles=5, tilings=8)


def _gym_tile_coder(task: CompareTask, env: gym.Env) -> TileCoder:
    settings = _GYM_TILES[task.env_id]
    low, high = env.observation_space.low.astype(np.float64), env.observation_space.high.astype(np.float64)
    shrunk = list(settings["shrunk_features"])
    low[shrunk], high[shrunk] = low[shrunk] * settings["shrink"], high[shrunk] * settings["shrink"]
    return TileCoder(low, high, tiles=settings["tiles"], tilings=8)


def _soccer_learner(learner: str, task: CompareTask) -> ISSConfig:
    return ShootConfig(learner=learner, condition=task.condition).agent_config()


def check_agents(task: CompareTask, agents: tuple[str, ...]) -> None:
    """Refuse an agent unknown to the task, naming the ones it offers."""
    unknown = [a for a in agents if a not in task.agents]
    if unknown:
        raise ValueError(f"agent(s) {unknown} do not run on {task.name}; it offers {list(task.agents)}")


def build_learner(agent: str, task: CompareTask, env: gym.Env, seed: int) -> Any:
    """The learner `agent` for `task` on `env`, seeded: anything with `train(env, trials)`."""
    check_agents(task, (agent,))
    if agent.startswith("iss"):
        if task.is_soccer:
            config = _soccer_learner(agent, task)
            return ISSAgent(env.observation_space, env.action_space, config=config, seed=seed)
        return ISSAgent(env.observation_space, env.action_space, config=ISSConfig(**GYM_LEARNERS[agent]), seed=seed)
    if agent in ("grid319", "uniform"):
        # The learner's own macro actions and Q-learning, over a fixed partition: only the states differ.
        partition = Grid319() if agent == "grid319" else UniformGrid(*SOCCER_UNIFORM_BOUNDS, bins=5)
        return ISSAgent(env.observation_space, env.action_space, config=_soccer_learner("iss-primitive", task), seed=seed,
                        states=FixedStates(partition))
    if agent == "tilecoding":
        if task.is_soccer:
            return SarsaLambdaAgent(_soccer_tile_coder(), env.action_space, seed=seed, failure_reward=-1.0)
        return SarsaLambdaAgent(
            _gym_tile_coder(task, env), env.action_space, seed=seed, gamma=1.0, epsilon=0.0, success_when="terminated"
        )
    if agent == "fqi":
        if task.is_soccer:
            return FittedQAgent(env.observation_space, env.action_space, seed=seed, failure_reward=-1.0)
        return FittedQAgent(env.observation_space, env.action_space, seed=seed, success_when="terminated")
    if agent == "dqn":
        from issrl.baselines.dqn import DQN_HYPERPARAMETERS, SOCCER_DQN, DQNAgent

        if task.is_soccer:
            return DQNAgent(env, seed=seed, **SOCCER_DQN)
        return DQNAgent(env, seed=seed, success_when="terminated", **DQN_HYPERPARAMETERS[task.env_id])
    if agent == "reactive":
        return ReactiveAgent(seed=seed)
    return ScriptedAgent(seed=seed)

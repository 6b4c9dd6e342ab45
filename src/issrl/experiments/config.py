"""Configuration of the paper's shooting experiment (section 6): one dataclass for CLI, files and plots.

The same `ShootConfig` is read from the command line and from TOML, written into every run folder
as `config.toml` (everything needed to rerun it), and quoted in plot titles.
"""

from __future__ import annotations

import hashlib
import inspect
import math
import re
import tomllib
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path
from typing import Any

import gymnasium as gym
import tomli_w

import issrl
from issrl.agent import ISSConfig
from issrl.envs.soccer import START_PRESETS, SoccerShootEnv
from issrl.persistence import atomic_write_bytes
from issrl.presets import CONDITIONS, REAL_ROBOT_AGENT_SETTINGS, REAL_ROBOT_ENV_KWARGS

__all__ = ["DEFAULT_LEARNER", "LEARNERS", "REAL_ROBOT_LEARNER", "ShootConfig", "SOCCER_AGENT_DEFAULTS",
           "default_learner", "load_config", "save_config"]

SOCCER_AGENT_DEFAULTS: dict[str, Any] = {
    # A goal pays +1; kicking the ball out of play terminates the trial too.
    "success_when": "positive_reward",
    "dt_s": 1.0 / 30.0,
    "lost_position_features": (0, 2),
    "lost_position_threshold": 1.5,
    # 1 / typical range: visible positions span [-1, 1]; sizes mostly 0-0.3; the goal's
    # orientation mostly within +-0.05 rad (the bounds +-pi/2 would make it invisible).
    "feature_weights": (0.5, 4.0, 0.5, 4.0, 10.0),
    "variance_threshold": 0.2,
    "eps": 0.1,
    "min_region_data": 30,
    # Kicking the ball out of play ends a trial; at the paper's -0.1 it would be cheaper than
    # going on (about -0.5 over the following actions), so the learner learned to kick it out.
    "failure_reward": -1.0,
    "gamma": 0.95,
    "epsilon": 0.1,  # section 6; the default learners and `iss` set 0
    # The paper's two split policies and one update per action: `ISSConfig`'s value split and
    # backward replay were measured on the gym tasks, and every soccer row predates them.
    "split_by": ("prediction", "reward"),
    "value_split_p": 0.001,
    "replay_backward": False,
}
"""The learner's settings for the soccer task: what the task's features and time step call for,
and the paper's split policies and single updates, which the soccer learners were measured over (a
named learner may set its own)."""

# The ablation's best and the default before iss-persist-time (README): primitive actions, states
# split only by rewards (policy B; no local models are fitted, nothing reads them), and greedy
# actions, the never-tried ones valued at initial_q = 0 above anything the -0.1 per action leaves
# (optimism explores, and no random action spoils a shot).
_ISS: dict[str, Any] = {"action_mode": "primitive", "split_by": ("reward",), "epsilon": 0.0}
# iss with a primitive cut by the step cap in its own state going on, if it moved the outputs,
# unless another is better by more than one action's cost (docs/research-log.md, "Actions that outlast the step
# cap").
_ISS_PERSIST: dict[str, Any] = {**_ISS, "cut_margin": 0.1}
# The real-robot condition's default (and the simulation's until session 27): iss-persist with
# time-consistent values, gamma per control step, no cost per decision and a cost per control step
# (`ISSConfig.time_cost`). Endless acting costs 0.01 / (1 - 0.995) = 2, what it costs `iss`
# (0.1 / (1 - 0.95)), more than failing (1): at 0.005 it cost what failing does and the learner
# idled on `paper` starts (docs/research-log.md, "Actions that outlast the step cap").
_ISS_PERSIST_TIME: dict[str, Any] = {
    **_ISS_PERSIST, "discount": "per_step", "gamma": 0.995, "action_reward": 0.0, "time_cost": 0.01,
}

# iss-persist-time with policy B crediting a whole trial's data with its outcome and dividing a state by
# the threshold cut that best separates the goals, within the learner issue's 50 states (uncapped
# it ran to 300 and scored less; docs/research-log.md, "Policy B along the alignment of ball and goal").
_ISS_OBLIQUE: dict[str, Any] = {**_ISS_PERSIST_TIME, "reward_credit": "trial", "reward_cut": "oblique", "max_states": 50}

# iss-persist-time with the motion split beside policy B, its cuts binding new places, within the
# learner issue's 50 states: level with iss-oblique on `paper` and whole on `easy`, where
# iss-oblique over-splits (docs/research-log.md, "The motion split on the soccer task").
_ISS_MOTION_B: dict[str, Any] = {**_ISS_PERSIST_TIME, "split_by": ("motion", "reward"), "max_states": 50}

# iss-persist-time's values over states from the returns: one cell for 300 trials, then the grid of axis
# cuts their returns support, the values started afresh (docs/research-log.md, "States from the returns").
_ISS_RETURN_GRID: dict[str, Any] = {**_ISS_PERSIST_TIME, "grid_after": 300}

# iss-return-grid whose grid also cuts the lost objects' positions at 0 where its returns did not:
# which side the ball and the goal are on (docs/research-log.md, "The lost objects' sides").
_ISS_LOST_SIDES: dict[str, Any] = {**_ISS_RETURN_GRID, "grid_lost_sides": True}

# iss-lost-sides whose grid drops the cuts across which the return only shifts: on `paper` starts
# the goal's size (docs/research-log.md, "Which of the grid's cuts the action needs").
_ISS_ACTION_CUTS: dict[str, Any] = {**_ISS_LOST_SIDES, "grid_action_cuts": True}

# iss-action-cuts whose states are the lost objects' sides from the first trial, its grid from the
# returns after 100 trials: in the real-robot condition's 72 trials on `paper` starts the four cells
# score more than one cell from the first trials on, and on `easy` less (docs/research-log.md, "The
# sides from the first trial").
_ISS_SIDES_FIRST: dict[str, Any] = {**_ISS_ACTION_CUTS, "grid_after": 100, "grid_sides_first": True}

LEARNERS: dict[str, dict[str, Any]] = {
    "iss": _ISS,
    # Section 4 as the paper states it: target-state actions, policies A and B, +1 at the goal and
    # -0.1 for every other action (a kick out of play included), gamma once per action, 10 % random,
    # one-step gradients in every condition.
    "iss-faithful": {"action_mode": "paper", "failure_reward": -0.1, "gamma": 0.9, "gradient_window": 1},
    # The paper's actions and splits with the task's failure reward and a longer horizon (docs/design.md).
    "iss-paper": {"action_mode": "paper"},
    # Primitive actions (each repeated until the state changes), policies A and B: the base of the
    # one-option rows below.
    "iss-primitive": {"action_mode": "primitive"},
    # One option each over iss-primitive: only rewards split states; greedy actions; planning from
    # the last 20,000 control steps after each trial.
    "iss-reward": {"action_mode": "primitive", "split_by": ("reward",)},
    "iss-greedy": {"action_mode": "primitive", "epsilon": 0.0},
    "iss-plan": {"action_mode": "primitive", "plan_memory": 20_000},
    # One option each over the default: the action split (after U-Tree), planning.
    "iss-action": {"action_mode": "primitive", "split_by": ("reward", "action"), "epsilon": 0.0},
    "iss-planned": {"action_mode": "primitive", "split_by": ("reward",), "epsilon": 0.0, "plan_memory": 20_000},
    "iss-persist": _ISS_PERSIST,
    "iss-persist-time": _ISS_PERSIST_TIME,
    "iss-oblique": _ISS_OBLIQUE,
    # iss-oblique less one of its two options each: the ablation rows of "Policy B along the
    # alignment of ball and goal" (README).
    "iss-trial-credit": {**_ISS_OBLIQUE, "reward_cut": "two_means"},
    "iss-oblique-cut": {**_ISS_OBLIQUE, "reward_credit": "action"},
    "iss-motion-b": _ISS_MOTION_B,
    "iss-return-grid": _ISS_RETURN_GRID,
    "iss-lost-sides": _ISS_LOST_SIDES,
    "iss-action-cuts": _ISS_ACTION_CUTS,
    "iss-sides-first": _ISS_SIDES_FIRST,
}
"""Named configurations of the learner on the soccer task, each over `SOCCER_AGENT_DEFAULTS`: the
rows of the comparison's ablation (`issrl compare --agents iss iss-faithful ...`)."""

DEFAULT_LEARNER = "iss-action-cuts"
"""The learner `issrl shoot` runs when none is named, in the simulation condition: over 30 `paper`
seeds 29.7 % against `iss-persist-time`'s 5.6 % (seeds 0-9); on `easy` a median of 100 % and 14
states over 20 seeds (three over 20 states); `wide` above every baseline (README, "The cuts the
action needs")."""

REAL_ROBOT_LEARNER = "iss-persist-time"
"""The learner the real-robot condition runs when none is named: its 72 trials come before
`DEFAULT_LEARNER`'s grid (built after trial 300), which would leave them one cell and Fig. 9
without a state space; this one segments within them (2-4 states on `easy` starts, README, "The
real-robot condition"). `iss-sides-first` scores more on `paper` starts (6.5 % of the last 20 of 72
trials against 2.0 % on seeds 0-9, 7.0 % against 4.0 % on seeds 10-19) and less on `easy` (83.0 %
against 100 %, seeds 0-19), and records every control step for its grid where this one keeps about
400 data."""


def default_learner(condition: str) -> str:
    """The named learner a run of `condition` takes when none is named."""
    return REAL_ROBOT_LEARNER if condition == "real-robot" else DEFAULT_LEARNER

_GOLDEN_RATIO_FRACTION = (math.sqrt(5.0) - 1.0) / 2.0


@dataclass(frozen=True)
class ShootConfig:
    """One shooting experiment: the task, the learner, the trial budget and what to save."""

    learner: str | None = None
    """The named learner configuration (`LEARNERS`); it names the run folder. None: the
    condition's default (`default_learner`, `named_learner`)."""
    start: str = "paper"
    """Start preset of the soccer task: easy, paper, wide or anywhere (`issrl.envs.starts`)."""
    condition: str = "simulation"
    """"simulation" (section 6, `issrl/SoccerShoot-v0`) or "real-robot" (section 7,
    `issrl/SoccerShootReal-v0`: image features, noise, delay, 30 ms sampling; `issrl.presets`)."""
    trials: int = 1500
    """Trials per run (the paper's Fig. 4 spans about 1,500)."""
    ball_change_trial: int | None = None
    """From this trial on the ball's radius is `ball_change_radius_m` (Fig. 6: trial 500)."""
    ball_change_radius_m: float = 0.16
    """The changed ball radius (twice the default 0.08 m: the diameter doubles)."""
    curriculum_trials: int = 0
    """Beyond the paper (docs/design.md, the predecessor's learning from easy missions): over this many
    first trials the share of `easy` starts falls linearly from 1 to 0, the rest use `start`.
    0: every trial uses `start`."""
    checkpoint_every: int = 100
    """Trials between checkpoints (the model and the metrics so far, written atomically)."""
    snapshot_trials: tuple[int, ...] = (1110,)
    """Trials after which a copy of the model is kept (Fig. 5 shows the state space at 1,110)."""
    env: dict[str, Any] = field(default_factory=dict)
    """Extra arguments of the soccer environment (noise of the real-robot condition, ...)."""
    agent: dict[str, Any] = field(default_factory=dict)
    """Learner hyperparameters (fields of `issrl.agent.ISSConfig`) over `SOCCER_AGENT_DEFAULTS` and
    the named `learner`'s settings."""

    def __post_init__(self) -> None:
        if self.learner is not None and self.learner not in LEARNERS:
            raise ValueError(f"learner={self.learner!r} is not one of {list(LEARNERS)}")
        if self.start not in START_PRESETS:
            raise ValueError(f"start={self.start!r} is not one of {list(START_PRESETS)}")
        if self.condition not in CONDITIONS:
            raise ValueError(f"condition={self.condition!r} is not one of {list(CONDITIONS)}")
        for name in ("trials", "checkpoint_every"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise ValueError(f"{name}={value!r} must be a positive integer")
        if not isinstance(self.curriculum_trials, int) or isinstance(self.curriculum_trials, bool) or self.curriculum_trials < 0:
            raise ValueError(f"curriculum_trials={self.curriculum_trials!r} must be a non-negative integer")
        if self.ball_change_trial is not None and (not isinstance(self.ball_change_trial, int) or self.ball_change_trial < 0):
            raise ValueError(f"ball_change_trial={self.ball_change_trial!r} must be a non-negative integer or absent")
        if not (math.isfinite(self.ball_change_radius_m) and self.ball_change_radius_m > 0):
            raise ValueError(f"ball_change_radius_m={self.ball_change_radius_m!r} must be positive")
        object.__setattr__(self, "snapshot_trials", tuple(int(t) for t in self.snapshot_trials))
        self.agent_config()  # validates the learner's settings now, not mid-run

    @property
    def named_learner(self) -> str:
        """The learner that runs: `learner`, or the condition's default."""
        return self.learner if self.learner is not None else default_learner(self.condition)

    @property
    def task(self) -> str:
        """The task's name in run folders: the environment and its start preset."""
        change = "" if self.ball_change_trial is None else f"-ballx2at{self.ball_change_trial}"
        curriculum = f"-from-easy{self.curriculum_trials}" if self.curriculum_trials else ""
        real = "Real" if self.condition == "real-robot" else ""
        return f"SoccerShoot{real}-{self.start}{curriculum}{change}"

    @property
    def env_id(self) -> str:
        """The registered environment of the condition."""
        return issrl.SOCCER_REAL_ENV_ID if self.condition == "real-robot" else issrl.SOCCER_ENV_ID

    @property
    def agent_name(self) -> str:
        """The learner's name in run folders: the named `learner`, followed by the settings that
        `agent` changes from it (`iss-paper+epsilon=0.02`), so a run's name says what ran.

        >>> ShootConfig(learner="iss-reward", agent={"epsilon": 0.02}).agent_name
        'iss-reward+epsilon=0.02'
        """
        ours, named = asdict(self.agent_config()), asdict(replace(self, agent={}).agent_config())
        changed = [f"{key}={_name_part(ours[key])}" for key in sorted(ours) if ours[key] != named[key]]
        if not changed:
            return self.named_learner
        suffix = "+".join(changed)
        if len(suffix) > 60:
            suffix = hashlib.sha256(suffix.encode()).hexdigest()[:10]
        return f"{self.named_learner}+{suffix}"

    def run_name(self, seed: int) -> str:
        """Folder name of one run: `{task}__{agent}__seed{n}`."""
        return f"{self.task}__{self.agent_name}__seed{seed}"

    def agent_config(self) -> ISSConfig:
        """The learner's settings: the soccer defaults (with the condition's time step), the
        condition's (`issrl.presets.REAL_ROBOT_AGENT_SETTINGS`), then the named learner's, then
        `agent`; a bad one raises a ValueError naming it (`agent.gamma=...`)."""
        dt_s = self.env_kwargs().get("control_dt_s", SOCCER_AGENT_DEFAULTS["dt_s"])
        condition = REAL_ROBOT_AGENT_SETTINGS if self.condition == "real-robot" else {}
        try:
            return ISSConfig.from_dict(
                {**SOCCER_AGENT_DEFAULTS, "dt_s": dt_s, **condition, **LEARNERS[self.named_learner], **self.agent}
            )
        except (TypeError, ValueError) as exc:
            raise ValueError(_named("agent", exc, {f.name for f in fields(ISSConfig)})) from None

    def env_kwargs(self) -> dict[str, Any]:
        """Arguments of the environment: the condition's preset, the start, then `env`."""
        preset = REAL_ROBOT_ENV_KWARGS if self.condition == "real-robot" else {}
        return {**preset, "start": self.start, **self.env}

    def make_env(self) -> gym.Env:
        """The experiment's environment; an unknown or bad `env` setting raises a ValueError naming
        it (`env.NAME`), before anything is run or written."""
        known = set(inspect.signature(SoccerShootEnv).parameters)
        unknown = sorted(f"env.{name}" for name in set(self.env) - known)
        if unknown:
            raise ValueError(f"unknown environment setting(s) {unknown}; known: {sorted(known)}")
        try:
            return gym.make(self.env_id, **self.env_kwargs())
        except (TypeError, ValueError) as exc:
            raise ValueError(_named("env", exc, known)) from None

    def start_for(self, trial: int) -> str:
        """The start preset of a trial: `start`, or `easy` with a share falling from 1 to 0 over
        the first `curriculum_trials` trials, spread evenly by a golden-ratio sequence (no
        random draw, so a resumed run starts its trials alike).

        >>> config = ShootConfig(curriculum_trials=100)
        >>> [config.start_for(t) for t in (0, 99, 100)]
        ['easy', 'paper', 'paper']
        >>> sum(config.start_for(t) == "easy" for t in range(100))
        50
        """
        easy_share = 1.0 - trial / self.curriculum_trials if trial < self.curriculum_trials else 0.0
        return "easy" if (trial * _GOLDEN_RATIO_FRACTION) % 1.0 < easy_share else self.start

    def reset_options(self, trial: int) -> dict[str, Any]:
        """The environment's reset options of a trial: its start preset (`start_for`) and, from
        `ball_change_trial` on, the changed ball (the environment change of Fig. 6).

        >>> ShootConfig(ball_change_trial=500).reset_options(500)
        {'start': 'paper', 'ball_radius': 0.16}
        """
        options: dict[str, Any] = {"start": self.start_for(trial)}
        if self.ball_change_trial is not None and trial >= self.ball_change_trial:
            options["ball_radius"] = self.ball_change_radius_m
        return options

    def with_overrides(self, overrides: dict[str, Any]) -> ShootConfig:
        """A copy with top-level fields, or `agent.NAME` / `env.NAME` entries, replaced."""
        top: dict[str, Any] = {}
        agent, env = dict(self.agent), dict(self.env)
        for key, value in overrides.items():
            if key.startswith("agent."):
                agent[key[6:]] = value
            elif key.startswith("env."):
                env[key[4:]] = value
            else:
                top[key] = value
        known = {f.name for f in fields(self)}
        unknown = sorted(set(top) - known)
        if unknown:
            raise ValueError(f"unknown setting(s) {unknown}; known: {sorted(known)} and agent.NAME, env.NAME")
        return replace(self, agent=agent, env=env, **top)

    def to_document(self) -> dict[str, Any]:
        """Plain TOML-ready data, the learner's settings resolved in full so that the file alone
        reruns the experiment; None fields are left out (TOML has no null)."""
        document = {key: value for key, value in asdict(self).items() if value is not None}
        document["agent"] = asdict(self.agent_config())
        document["learner"] = self.named_learner
        document["snapshot_trials"] = list(self.snapshot_trials)
        document["issrl_version"] = issrl.__version__
        document["env_id"] = self.env_id
        return document


def _named(group: str, exc: Exception, names: set[str]) -> str:
    """An error message of a settings group, with the group's prefix on the setting it names
    (ISSConfig's and the environment's messages start with `name=value`)."""
    message = str(exc)
    if any(message.startswith(f"{name}=") for name in names):
        return f"{group}.{message}"
    return f"{group} settings: {message}"


def differences(old: dict[str, Any], new: dict[str, Any], prefix: str = "") -> list[str]:
    """The settings whose values differ between two configuration documents, as `name: old -> new`
    (nested tables by dotted names).

    >>> differences({"trials": 10, "agent": {"gamma": 0.9}}, {"trials": 10, "agent": {"gamma": 0.95}})
    ['agent.gamma: 0.9 -> 0.95']
    """
    lines = []
    for key in sorted(set(old) | set(new)):
        before, after = old.get(key), new.get(key)
        if isinstance(before, dict) and isinstance(after, dict):
            lines += differences(before, after, f"{prefix}{key}.")
        elif before != after:
            lines.append(f"{prefix}{key}: {before!r} -> {after!r}")
    return lines


def _name_part(value: Any) -> str:
    text = ",".join(map(str, value)) if isinstance(value, tuple | list) else str(value)
    return re.sub(r"[^A-Za-z0-9._,=-]", "", text)


def save_config(config: ShootConfig, path: str | Path) -> None:
    """Write `config.toml` atomically."""
    atomic_write_bytes(path, tomli_w.dumps(_tomlable(config.to_document())).encode("utf-8"))


def load_config(path: str | Path) -> ShootConfig:
    """Read a TOML experiment file, naming the file and the problem when it is wrong."""
    try:
        document = tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise FileNotFoundError(f"{path} does not exist") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path} is not valid TOML: {exc}") from None
    document.pop("issrl_version", None)
    document.pop("env_id", None)
    known = {f.name for f in fields(ShootConfig)}
    unknown = sorted(set(document) - known)
    if unknown:
        raise ValueError(f"{path}: unknown setting(s) {unknown}; known: {sorted(known)}")
    try:
        return ShootConfig(**document)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{path}: {exc}") from None


def _tomlable(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _tomlable(v) for k, v in value.items() if v is not None}
    if isinstance(value, tuple | list):
        return [_tomlable(v) for v in value]
    return value

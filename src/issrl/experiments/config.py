"""Configuration of the paper's shooting experiment (section 6): one dataclass for CLI, files and plots.

The same `ShootConfig` is read from the command line and from TOML, written into every run folder
as `config.toml` (everything needed to rerun it), and quoted in plot titles.
"""

from __future__ import annotations

import hashlib
import inspect
import re
import tomllib
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path
from typing import Any

import gymnasium as gym
import tomli_w

import issrl
from issrl.envs.soccer import START_PRESETS, SoccerShootEnv
from issrl.learner import LEARNERS, ISSConfig, TaskFacts, named_learner
from issrl.learner.checks import check_count, check_positive, is_count
from issrl.learner.config import flatten, merged
from issrl.persistence import atomic_write_bytes
from issrl.presets import CONDITIONS, REAL_ROBOT_ENV_KWARGS, task_facts

__all__ = [
    "DEFAULT_LEARNER", "REAL_ROBOT_LEARNER", "ShootConfig", "default_learner", "load_config", "parse_settings", "save_config",
]

DEFAULT_LEARNER = "iss-action-cuts"
"""The learner `issrl shoot` runs when none is named, in the simulation condition
(docs/research-log.md, "Which of the grid's cuts the action needs")."""

REAL_ROBOT_LEARNER = "iss-persist-time"
"""The learner the real-robot condition runs when none is named: its 72 trials come before
`DEFAULT_LEARNER`'s grid (built after trial 300), which would leave them one cell and Fig. 9
without a state space; this one segments within them (docs/research-log.md, "The real-robot
condition")."""


def default_learner(condition: str) -> str:
    """The named learner a run of `condition` takes when none is named."""
    return REAL_ROBOT_LEARNER if condition == "real-robot" else DEFAULT_LEARNER

@dataclass(frozen=True)
class ShootConfig:
    """One shooting experiment: the task, the learner, the trial budget and what to save."""

    learner: str | None = None
    """The named learner (`issrl.learner.LEARNERS`); it names the run folder. None: the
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
    checkpoint_every: int = 100
    """Trials between checkpoints (the model and the metrics so far, written atomically)."""
    snapshot_trials: tuple[int, ...] = (1110,)
    """Trials after which a copy of the model is kept (Fig. 5 shows the state space at 1,110)."""
    env: dict[str, Any] = field(default_factory=dict)
    """Extra arguments of the soccer environment (noise of the real-robot condition, ...)."""
    agent: dict[str, Any] = field(default_factory=dict)
    """The learner's settings over the named `learner`'s, as nested tables of `ISSConfig.to_dict`
    (`{"values": {"alpha": 0.1}}`; `--set agent.values.alpha=0.1`)."""

    def __post_init__(self) -> None:
        if self.learner is not None and self.learner not in LEARNERS:
            raise ValueError(f"learner={self.learner!r} is not one of {list(LEARNERS)}")
        if self.start not in START_PRESETS:
            raise ValueError(f"start={self.start!r} is not one of {list(START_PRESETS)}")
        if self.condition not in CONDITIONS:
            raise ValueError(f"condition={self.condition!r} is not one of {list(CONDITIONS)}")
        for name in ("trials", "checkpoint_every"):
            check_count(name, getattr(self, name))
        if self.ball_change_trial is not None:
            check_count("ball_change_trial", self.ball_change_trial, least=0, alternative=" or absent")
        check_positive("ball_change_radius_m", self.ball_change_radius_m)
        if not isinstance(self.snapshot_trials, list | tuple) or not all(is_count(t) for t in self.snapshot_trials):
            raise ValueError(f"snapshot_trials={self.snapshot_trials!r} must be a list of trial counts")
        object.__setattr__(self, "snapshot_trials", tuple(self.snapshot_trials))
        for name in ("env", "agent"):
            if not isinstance(getattr(self, name), dict):
                raise ValueError(f"{name}={getattr(self, name)!r} must be a table of settings")
        self.agent_config()  # validates the learner's settings now, not mid-run
        self._check_writable()

    @property
    def named_learner(self) -> str:
        """The learner that runs: `learner`, or the condition's default."""
        return self.learner if self.learner is not None else default_learner(self.condition)

    @property
    def task(self) -> str:
        """The task's name in run folders: the environment, its start preset, a change of the ball
        and the environment's settings that `env` changes, so runs of other tasks never share a folder.

        >>> ShootConfig(start="easy", ball_change_trial=500, env={"sensor_noise_std": 0.01}).task
        'SoccerShoot-easy-ballx2at500+sensor_noise_std=0.01'
        """
        change = ""
        if self.ball_change_trial is not None:
            ball = "x2" if self.ball_change_radius_m == 0.16 else _name_part(self.ball_change_radius_m)
            change = f"-ball{ball}at{self.ball_change_trial}"
        real = "Real" if self.condition == "real-robot" else ""
        return f"SoccerShoot{real}-{self.start}{change}{_suffix(self.env)}"

    @property
    def env_id(self) -> str:
        """The registered environment of the condition."""
        return issrl.SOCCER_REAL_ENV_ID if self.condition == "real-robot" else issrl.SOCCER_ENV_ID

    @property
    def agent_name(self) -> str:
        """The learner's name in run folders: the named `learner`, followed by the settings that
        `agent` changes from it, so a run's name says what ran.

        >>> ShootConfig(learner="iss-faithful", agent={"actions": {"epsilon": 0.02}}).agent_name
        'iss-faithful+actions.epsilon=0.02'
        """
        ours = flatten(self.agent_config().to_dict())
        named = flatten(replace(self, agent={}).agent_config().to_dict())
        changed = {key: value for key, value in ours.items() if _differs(key, value, named)}
        return f"{self.named_learner}{_suffix(changed)}"

    def run_name(self, seed: int) -> str:
        """Folder name of one run: `{task}__{agent}__seed{n}`."""
        return f"{self.task}__{self.agent_name}__seed{seed}"

    def agent_config(self) -> ISSConfig:
        """The learner's settings: the named learner's, then `agent`; a bad one raises a
        ValueError naming it (`agent.states.eps=...`)."""
        return named_learner(self.named_learner, self.agent, prefix="agent.")

    def _check_writable(self) -> None:
        """Refuse settings that `config.toml` cannot hold (a file has no null: a None over a named
        learner's value would read back as that value), naming them."""
        written = tomllib.loads(tomli_w.dumps(_tomlable(self.to_document())))["agent"]
        ours = flatten(self.agent_config().to_dict())
        lost = sorted(f"agent.{key}={value!r}" for key, value in ours.items()
                      if value != flatten(named_learner(self.named_learner, written).to_dict()).get(key))
        if lost:
            raise ValueError(f"{', '.join(lost)} cannot be written to config.toml (a file has no null); "
                             "leave the setting at the named learner's value or give a number")

    @property
    def task_facts(self) -> TaskFacts:
        """What the learner is told of the task: the condition's facts with the environment's
        control step (`issrl.presets.task_facts`)."""
        return task_facts(self.condition, self.env_kwargs().get("control_dt_s"))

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

    def reset_options(self, trial: int) -> dict[str, Any]:
        """The environment's reset options of a trial: its start preset and, from
        `ball_change_trial` on, the changed ball (the environment change of Fig. 6).

        >>> ShootConfig(ball_change_trial=500).reset_options(500)
        {'start': 'paper', 'ball_radius': 0.16}
        """
        options: dict[str, Any] = {"start": self.start}
        if self.ball_change_trial is not None and trial >= self.ball_change_trial:
            options["ball_radius"] = self.ball_change_radius_m
        return options

    def with_overrides(self, overrides: dict[str, Any]) -> ShootConfig:
        """A copy with top-level fields, or `agent.PART.NAME` / `env.NAME` entries, replaced."""
        top: dict[str, Any] = {}
        agent, env = dict(self.agent), dict(self.env)
        for key, value in overrides.items():
            if key.startswith("agent."):
                path = key[6:].split(".")
                for name in reversed(path):
                    value = {name: value}
                agent = merged(agent, value)
            elif key in ("agent", "env"):
                if not isinstance(value, dict):
                    raise ValueError(f"{key}={value!r} must be a table of settings, or name one: {key}.NAME=VALUE")
                if key == "agent":
                    agent = merged(agent, value)
                else:
                    env.update(value)
            elif key.startswith("env."):
                env[key[4:]] = value
            else:
                top[key] = value
        known = {f.name for f in fields(self)}
        unknown = sorted(set(top) - known)
        if unknown:
            raise ValueError(f"unknown setting(s) {unknown}; known: {sorted(known)} and agent.PART.NAME, env.NAME")
        return replace(self, agent=agent, env=env, **top)

    def to_document(self) -> dict[str, Any]:
        """Plain TOML-ready data, the learner's settings resolved in full so that the file alone
        reruns the experiment; None fields are left out (TOML has no null)."""
        document = {key: value for key, value in asdict(self).items() if value is not None}
        document["env"] = _tomlable(self.env)  # lists where a caller gave tuples, as a file reads them back
        agent = self.agent_config().to_dict()
        if agent["actions"]["persist"] is None:
            agent["actions"]["persist"] = False  # a file has no null, and no table would mean the named learner's
        document["agent"] = agent
        document["learner"] = self.named_learner
        document["snapshot_trials"] = list(self.snapshot_trials)
        document["issrl_version"] = issrl.__version__
        document["env_id"] = self.env_id
        return document


def parse_settings(pairs: Sequence[str]) -> dict[str, Any]:
    """`--set name=value` pairs, each value read as TOML (0.2, "easy", [1, 2], true)."""
    settings: dict[str, Any] = {}
    for pair in pairs:
        name, sep, text = pair.partition("=")
        if not sep or not name:
            raise ValueError(f"--set {pair!r} is not name=value")
        try:
            settings[name.strip()] = tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            settings[name.strip()] = text
    return settings


def _named(group: str, exc: Exception, names: set[str]) -> str:
    """An error message of a settings group, with the group's prefix on the setting it names
    (the environment's messages start with `name=value`)."""
    message = str(exc)
    if any(message.startswith(f"{name}=") for name in names):
        return f"{group}.{message}"
    return f"{group} settings: {message}"


def differences(old: dict[str, Any], new: dict[str, Any], prefix: str = "") -> list[str]:
    """The settings whose values differ between two configuration documents, as `name: old -> new`
    (nested tables by dotted names).

    >>> differences({"trials": 10, "agent": {"values": {"alpha": 0.25}}}, {"trials": 10, "agent": {"values": {"alpha": 0.5}}})
    ['agent.values.alpha: 0.25 -> 0.5']
    """
    lines = []
    for key in sorted(set(old) | set(new)):
        before, after = old.get(key), new.get(key)
        if isinstance(before, dict) and isinstance(after, dict):
            lines += differences(before, after, f"{prefix}{key}.")
        elif before != after:
            lines.append(f"{prefix}{key}: {before!r} -> {after!r}")
    return lines


def _differs(key: str, value: Any, named: dict[str, Any]) -> bool:
    """Whether a flattened setting differs from the named learner's, a table turned off (None, as
    `actions.persist`) included."""
    if key in named:
        return bool(value != named[key])
    return value is not None or any(other.startswith(key + ".") for other in named)


def _suffix(changed: dict[str, Any]) -> str:
    """`+key=value+...` for a folder name, or a hash of it when longer than 60 characters."""
    if not changed:
        return ""
    text = "+".join(f"{key}={_name_part(changed[key])}" for key in sorted(changed))
    return "+" + (text if len(text) <= 60 else hashlib.sha256(text.encode()).hexdigest()[:10])


def _name_part(value: Any) -> str:
    if value is None:
        return "false"  # a table turned off, as a config file writes it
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

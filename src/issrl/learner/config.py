"""The settings of the learner (`issrl.learner.agent.ISSAgent`), one small typed config for each part.

- `states`: the state-space strategy with its own settings: `SegmentationConfig` (the paper's,
  4.1-4.2), `ReturnGridConfig` (the grid from the returns) or `FixedGridConfig` (a given partition);
- `values`: eq. 1 and its rewards (`ValuesConfig`, `issrl.learner.rewards`);
- `actions`: section 4.3's actions (`ActionsConfig`).

A rule between settings is a type: a state space that has no local models cannot serve
target-state actions, and the grid from the returns needs rewards per control step; each is
refused in one line when the config is made. The task's facts (the goal, the norm's weights, the
time step, the lost objects) are not settings: `issrl.learner.facts.TaskFacts`.

A config is plain data both ways (`to_dict`, `from_dict`): a strategy by its `strategy` name, a
reward scheme by its `scheme`, each with the fields it sets; what a mapping leaves out is the
default. The named learners (`issrl.learner.named`) are such mappings in TOML files.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields
from typing import Any, ClassVar

from issrl.learner.checks import check_choice, check_count, check_finite, check_flag, check_non_negative, check_range
from issrl.learner.return_grid import ReturnGridConfig
from issrl.learner.return_tree import ReturnTreeConfig
from issrl.learner.rewards import REWARD_SCHEMES, EnvRewards, Rewards
from issrl.learner.segmented import SegmentationConfig
from issrl.learner.states import FixedGridConfig

__all__ = [
    "ACTION_MODES", "STRATEGIES", "ActionsConfig", "ISSConfig", "Persist", "StatesConfig", "ValuesConfig",
    "flatten", "merged",
]

ACTION_MODES = ("paper", "primitive")

StatesConfig = SegmentationConfig | ReturnGridConfig | ReturnTreeConfig | FixedGridConfig
"""A state-space strategy's settings."""

STRATEGIES: dict[str, type[SegmentationConfig] | type[ReturnGridConfig]] = {
    SegmentationConfig.strategy: SegmentationConfig, ReturnGridConfig.strategy: ReturnGridConfig,
    ReturnTreeConfig.strategy: ReturnTreeConfig,
}
"""The strategies a configuration file can name (a fixed grid is given as an object)."""


@dataclass(frozen=True)
class ValuesConfig:
    """Eq. 1: its step size, rewards and discount, the value of untried actions, and the backward
    replay of each trial."""

    alpha: float = 0.25
    """Learning rate of eq. 1."""
    rewards: Rewards = field(default_factory=EnvRewards)
    """What an action earns and how it is discounted: the environment's rewards (`EnvRewards`), or
    the paper's scheme (`PaperRewards`, `TimeRewards`) for a task whose termination is its goal."""
    initial_q: float = 0.0
    """Q of actions never tried, and of states that hold no data after a split. Under the paper's
    schemes, which pay <= 0 short of the goal, 0 is optimistic and untried actions are tried
    first; under the environment's rewards `untried_first` tries them first whatever it is."""
    replay_backward: bool = True
    """After each trial, eq. 1 again over its actions from the last to the first, so a goal's value
    is passed back along the whole trial in one pass (beyond the paper; docs/design.md)."""

    def __post_init__(self) -> None:
        check_range("alpha", self.alpha, 0.0, 1.0)
        check_finite("initial_q", self.initial_q)
        check_flag("replay_backward", self.replay_backward)
        if not isinstance(self.rewards, Rewards):
            raise ValueError(f"rewards={self.rewards!r} must be EnvRewards, PaperRewards or TimeRewards")

    @property
    def untried_first(self) -> bool:
        """Whether untried actions are tried first, before any learned value: with the
        environment's rewards, whose sign nothing tells, `initial_q` is not known to be
        optimistic; the paper's schemes pay <= 0 for every action short of the goal, so 0 is."""
        return isinstance(self.rewards, EnvRewards)

    def to_dict(self) -> dict[str, Any]:
        return {**asdict(self), "rewards": {"scheme": self.rewards.scheme, **asdict(self.rewards)}}


@dataclass(frozen=True)
class Persist:
    """A repeated primitive cut by the step cap in its own state goes on (beyond the paper;
    docs/research-log.md, "Actions that outlast the step cap")."""

    margin: float = 0.1
    """It goes on unless another offered action's value is higher by more than this."""
    moved: float = 0.1
    """Only if it moved the sensor output by more than this (weighted norm) since it began: one
    that moved nothing (stop at rest, backing into a wall) is chosen afresh."""

    def __post_init__(self) -> None:
        check_non_negative("margin", self.margin)
        check_non_negative("moved", self.moved)


@dataclass(frozen=True)
class ActionsConfig:
    """Section 4.3's actions and how one is chosen."""

    mode: str = "primitive"
    """"paper": target states where every object is in view (eq. 2), primitives where one is lost;
    "primitive": every action is one primitive repeated until the state changes."""
    epsilon: float = 0.0
    """Share of random actions (section 6: 10 %); 0 explores by optimism (`ValuesConfig.initial_q`)."""
    max_macro_steps: int = 60
    """An action that has not changed the state after this many control steps ends (4.1)."""
    persist: Persist | None = None
    """None: a fresh choice at every cut by `max_macro_steps` (`persist = false` in a file)."""

    def __post_init__(self) -> None:
        check_choice("mode", self.mode, ACTION_MODES)
        check_range("epsilon", self.epsilon, 0.0, 1.0)
        check_count("max_macro_steps", self.max_macro_steps)
        if self.persist is not None and not isinstance(self.persist, Persist):
            raise ValueError(f"persist={self.persist!r} must be a Persist or None")

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class ISSConfig:
    """The learner: its state-space strategy, its values and its actions (module docstring).

    `ISSConfig()` is the learner on any Gymnasium task with no settings (the named learner `iss`).
    """

    states: StatesConfig = field(default_factory=SegmentationConfig)
    values: ValuesConfig = field(default_factory=ValuesConfig)
    actions: ActionsConfig = field(default_factory=ActionsConfig)

    PARTS: ClassVar[tuple[str, ...]] = ("states", "values", "actions")

    def __post_init__(self) -> None:
        if not isinstance(self.states, StatesConfig):
            raise ValueError(f"states={self.states!r} must be a state-space strategy's config")
        if not isinstance(self.values, ValuesConfig) or not isinstance(self.actions, ActionsConfig):
            raise ValueError("values and actions must be a ValuesConfig and an ActionsConfig")
        if self.actions.mode == "paper" and not self.states.local_models:
            raise ValueError(f"actions.mode='paper' drives to target states by the local models of eq. 2, which "
                             f"states.strategy={self.states.strategy!r} has none of; use actions.mode='primitive'")
        self.states.check_with(self.values.rewards)

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON data: each part's fields, the strategy and the reward scheme by name."""
        return {"states": self.states.to_dict(), "values": self.values.to_dict(), "actions": self.actions.to_dict()}

    @classmethod
    def from_dict(cls, values: dict[str, Any], prefix: str = "") -> ISSConfig:
        """Build from a mapping like `to_dict`'s, the defaults for what it leaves out; an unknown or
        bad setting raises a ValueError that names it by its dotted path after `prefix`
        (`states.eps=-1 ...`)."""
        _known(prefix, values, cls.PARTS)
        states = _table(f"{prefix}states", values.get("states", {}))
        name = states.pop("strategy", SegmentationConfig.strategy)
        if name not in STRATEGIES:
            raise ValueError(f"{prefix}states.strategy={name!r} is not one of {list(STRATEGIES)}")
        values_part = _table(f"{prefix}values", values.get("values", {}))
        rewards = _table(f"{prefix}values.rewards", values_part.pop("rewards", {}))
        scheme = rewards.pop("scheme", EnvRewards.scheme)
        if scheme not in REWARD_SCHEMES:
            raise ValueError(f"{prefix}values.rewards.scheme={scheme!r} is not one of {list(REWARD_SCHEMES)}")
        actions = _table(f"{prefix}actions", values.get("actions", {}))
        persist = actions.pop("persist", None)
        if persist is False:
            persist = None
        parts = {
            "states": _build(f"{prefix}states.", STRATEGIES[name], states, ("strategy",)),
            "values": _build(f"{prefix}values.", ValuesConfig, values_part,
                             rewards=_build(f"{prefix}values.rewards.", REWARD_SCHEMES[scheme], rewards, ("scheme",))),
            "actions": _build(f"{prefix}actions.", ActionsConfig, actions,
                              persist=None if persist is None else
                              _build(f"{prefix}actions.persist.", Persist, _table(f"{prefix}actions.persist", persist))),
        }
        try:
            return cls(**parts)
        except ValueError as exc:
            raise ValueError(f"{prefix}{exc}") from None


def _table(name: str, value: Any) -> dict[str, Any]:
    """A copy of a table of settings; anything else raises naming `name`."""
    if not isinstance(value, dict):
        raise ValueError(f"{name}={value!r} must be a table of settings")
    return dict(value)


def _known(prefix: str, values: Any, names: tuple[str, ...]) -> None:
    if not isinstance(values, dict):
        raise ValueError(f"{prefix.rstrip('.') or 'the learner'} must be a table of settings, not {values!r}")
    unknown = sorted(set(values) - set(names))
    if unknown:
        raise ValueError(f"unknown setting(s) {[prefix + name for name in unknown]}; known: "
                         f"{sorted(prefix + name for name in names)}")


def _build(prefix: str, cls: type, values: dict[str, Any], chosen_by: tuple[str, ...] = (), **parts: Any) -> Any:
    """`cls` from `values` (lists read as tuples), with the nested `parts` already built; an
    unknown name or a bad value raises naming it with `prefix`, listing as known the names that
    chose `cls` (`chosen_by`, read before) beside its fields."""
    names = chosen_by + tuple(f.name for f in fields(cls))
    _known(prefix, {**values, **parts}, names)
    given = {k: tuple(v) if isinstance(v, list) else v for k, v in values.items()}
    try:
        return cls(**given, **parts)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{prefix}{exc}") from None


def flatten(document: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """A nested settings document as one level of dotted names.

    >>> flatten({"values": {"alpha": 0.1, "rewards": {"gamma": 0.9}}})
    {'values.alpha': 0.1, 'values.rewards.gamma': 0.9}
    """
    flat: dict[str, Any] = {}
    for key, value in document.items():
        if isinstance(value, dict):
            flat.update(flatten(value, f"{prefix}{key}."))
        else:
            flat[f"{prefix}{key}"] = value
    return flat


def merged(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    """`base` with the settings of `over` put in, table by table; a table whose `strategy` or
    `scheme` `over` changes is replaced, since the other kind has other settings.

    >>> merged({"states": {"eps": 0.1, "beta": 0.7}}, {"states": {"eps": 0.2}})
    {'states': {'eps': 0.2, 'beta': 0.7}}
    >>> merged({"rewards": {"scheme": "time", "step_cost": 0.01}}, {"rewards": {"scheme": "paper"}})
    {'rewards': {'scheme': 'paper'}}
    """
    out = dict(base)
    for key, value in over.items():
        kept = out.get(key)
        if isinstance(value, dict) and isinstance(kept, dict) and not _other_kind(kept, value):
            out[key] = merged(kept, value)
        else:
            out[key] = value
    return out


def _other_kind(base: dict[str, Any], over: dict[str, Any]) -> bool:
    """Whether `over` names another strategy or reward scheme than `base`."""
    return any(name in over and over[name] != base.get(name) for name in ("strategy", "scheme"))

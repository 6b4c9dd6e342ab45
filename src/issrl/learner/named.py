"""The named learners: the few configurations a user chooses among, as data.

Each is a TOML file in `issrl/learner/named/` whose first line is a comment saying what it is and
linking the research-log finding that chose it, and whose tables set what it changes from the
defaults of `issrl.learner.config` (`ISSConfig.from_dict`). A name means the same on every task:
what differs between tasks is the task's facts (`issrl.learner.facts.TaskFacts`), not the learner.
"""

from __future__ import annotations

import tomllib
from importlib import resources
from typing import Any

from issrl.learner.config import ISSConfig, merged

__all__ = ["LEARNERS", "learner_document", "named_learner"]

LEARNERS = ("iss", "iss-faithful", "iss-action-cuts", "iss-persist-time")
"""The named learners, in the order tables list them: the default on any Gymnasium task, the
paper as written, the soccer simulation's default and the real-robot condition's."""


def _text(name: str) -> str:
    if name not in LEARNERS:
        raise ValueError(f"learner={name!r} is not one of {list(LEARNERS)}")
    return resources.files("issrl.learner").joinpath("named", f"{name}.toml").read_text(encoding="utf-8")


def learner_document(name: str) -> dict[str, Any]:
    """The settings a named learner's file gives (over the defaults)."""
    return tomllib.loads(_text(name))


def named_learner(name: str, overrides: dict[str, Any] | None = None, prefix: str = "") -> ISSConfig:
    """The named learner's configuration, with `overrides` (a nested mapping, as `to_dict` gives)
    put in; an unknown name or a bad setting raises a ValueError naming it (after `prefix`)."""
    return ISSConfig.from_dict(merged(learner_document(name), overrides or {}), prefix)

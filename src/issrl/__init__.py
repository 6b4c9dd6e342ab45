"""issrl: reinforcement learning with incremental state space segmentation.

After Takahashi, Asada and Hosoda, "Reasonable Performance in Less Learning Time by Real Robot
Based on Incremental State Space Segmentation", IROS 1996. Importing the package registers the
soccer shooting task as the Gymnasium environment ``issrl/SoccerShoot-v0`` (the simulation of
section 6) and ``issrl/SoccerShootReal-v0`` (the real-robot condition of section 7, see
`issrl.presets`).

The import is light: the learner's names (`ISSAgent`, `ISSConfig`, `TaskFacts`,
`named_learner`) load on first use, and the environments are registered as soon as Gymnasium is
imported (at once if it already is), so that `issrl --version` answers without loading numpy.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
from typing import Any

__version__ = "0.3.0"

SOCCER_ENV_ID = "issrl/SoccerShoot-v0"
SOCCER_MAX_EPISODE_STEPS = 450
"""Time limit of one trial: 450 control steps of 1/30 s, i.e. 15 s of simulated time."""

SOCCER_REAL_ENV_ID = "issrl/SoccerShootReal-v0"

__all__ = [
    "ISSAgent", "ISSConfig", "SOCCER_ENV_ID", "SOCCER_MAX_EPISODE_STEPS", "SOCCER_REAL_ENV_ID", "TaskFacts", "__version__",
    "named_learner",
]

_LEARNER_NAMES = ("ISSAgent", "ISSConfig", "TaskFacts", "named_learner")


def __getattr__(name: str) -> Any:
    if name in _LEARNER_NAMES:
        return getattr(importlib.import_module("issrl.learner"), name)
    raise AttributeError(f"module 'issrl' has no attribute {name!r}")


def _register_environments() -> None:
    """Register the two soccer environments with Gymnasium (once)."""
    from gymnasium.envs.registration import register, registry

    from issrl.presets import REAL_ROBOT_ENV_KWARGS, REAL_ROBOT_MAX_EPISODE_STEPS

    # gymnasium's passive checker is left out: the full `check_env` runs in the test suite, and the
    # passive one breaks an env whose first reset was refused (its data-reuse check then fails at
    # the next step with "cannot unpack non-iterable NoneType", gymnasium 1.x).
    if SOCCER_ENV_ID not in registry:
        register(id=SOCCER_ENV_ID, entry_point="issrl.envs.soccer:SoccerShootEnv",
                 max_episode_steps=SOCCER_MAX_EPISODE_STEPS, disable_env_checker=True)
    if SOCCER_REAL_ENV_ID not in registry:
        register(id=SOCCER_REAL_ENV_ID, entry_point="issrl.envs.soccer:SoccerShootEnv",
                 max_episode_steps=REAL_ROBOT_MAX_EPISODE_STEPS, kwargs=REAL_ROBOT_ENV_KWARGS, disable_env_checker=True)


class _RegisterWhenGymnasiumLoads(importlib.abc.MetaPathFinder):
    """Registers the environments right after Gymnasium's own import, the first time it happens."""

    def find_spec(self, fullname: str, path: Any, target: Any = None) -> Any:
        if fullname != "gymnasium":
            return None
        sys.meta_path.remove(self)
        spec = importlib.util.find_spec(fullname)
        if spec is None or spec.loader is None:
            return spec
        run_module = spec.loader.exec_module

        def exec_module(module: Any) -> None:
            run_module(module)
            _register_environments()

        spec.loader.exec_module = exec_module  # type: ignore[method-assign]
        return spec


if "gymnasium" in sys.modules:
    _register_environments()
elif not any(isinstance(finder, _RegisterWhenGymnasiumLoads) for finder in sys.meta_path):
    sys.meta_path.insert(0, _RegisterWhenGymnasiumLoads())

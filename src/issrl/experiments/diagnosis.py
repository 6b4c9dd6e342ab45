"""Swap experiments: which part of the learner fails (DESIGN 10, the learner issue's first step).

The learner's macro actions and values are run on `easy` soccer starts (primitive actions, the
soccer settings) over four state spaces, each a constructor argument of `ISSAgent`:

- `learned`: the paper's segmentation, growing as it learns (policies A and B);
- `grid319`: the predecessor's 319 fixed states (`FixedStates(Grid319())`);
- `frozen`: a partition learned for `freeze_after` trials, then frozen (`FrozenStates`), with
  values learned afresh on it;
- `policy B only`: the segmentation with policy A switched off (`variance_threshold` = 1e9), so
  states split only where one primitive led both to the goal and elsewhere.

If the values over a fixed or frozen partition learn where the growing one does not, the
partition's growth is what fails.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import gymnasium as gym
import numpy as np

import issrl
from issrl.agent import ISSAgent
from issrl.baselines import Grid319
from issrl.experiments.config import ShootConfig
from issrl.learner import FixedStates, FrozenStates, SegmentedStates

__all__ = ["SWAPS", "SwapResult", "swap_run", "swap_table"]

SWAPS = ("learned", "grid319", "frozen", "policy B only")


@dataclass(frozen=True)
class SwapResult:
    """One swap run: success over the last `window` trials, states at the end, splits by policy."""

    swap: str
    seed: int
    trials: int
    success: float
    states: int
    splits_a: int
    splits_b: int


def swap_run(swap: str, seed: int, trials: int, freeze_after: int = 100, window: int = 200) -> SwapResult:
    """Train the learner on `easy` starts over the state space named `swap` (one of `SWAPS`)."""
    if swap not in SWAPS:
        raise ValueError(f"unknown swap {swap!r}; known: {list(SWAPS)}")
    if trials < 1 or freeze_after < 1 or window < 1:
        raise ValueError(f"trials={trials}, freeze_after={freeze_after} and window={window} must be positive")
    env = gym.make(issrl.SOCCER_ENV_ID, start="easy")
    overrides = {"action_mode": "primitive", **({"variance_threshold": 1e9} if swap == "policy B only" else {})}
    config = ShootConfig(start="easy", agent=overrides).agent_config()
    states = None
    if swap == "grid319":
        states = FixedStates(Grid319())
    elif swap == "frozen":
        partition = ISSAgent(env.observation_space, env.action_space, config=config, seed=seed)
        partition.train(env, freeze_after)
        states = FrozenStates(partition.states_)  # type: ignore[arg-type]
    agent = ISSAgent(env.observation_space, env.action_space, config=config, seed=seed, states=states)
    log = agent.train(env, trials)
    env.close()
    counted = agent.states_ if type(agent.states_) is SegmentedStates else None
    splits = counted.splits if counted is not None else {"A": 0, "B": 0}
    return SwapResult(
        swap, seed, trials, float(np.mean(log.success[-window:])), int(log.n_states[-1]), splits["A"], splits["B"]
    )


def swap_table(results: Sequence[SwapResult]) -> list[dict[str, object]]:
    """Per swap: the seeds' success (and their median), states and splits, in `SWAPS` order."""
    rows = []
    for swap in SWAPS:
        runs = [r for r in results if r.swap == swap]
        if runs:
            rows.append({
                "swap": swap, "seeds": [r.seed for r in runs], "success": [r.success for r in runs],
                "median": float(np.median([r.success for r in runs])), "states": [r.states for r in runs],
                "splits A / B": [(r.splits_a, r.splits_b) for r in runs],
            })
    return rows

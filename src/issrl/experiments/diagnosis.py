"""Swap experiments: which part of the learner fails (docs/design.md, the learner issue's first step).

The learner's macro actions and values (a named learner of `issrl.experiments.config.LEARNERS`,
`iss-primitive` unless told) are run on soccer starts (`easy` unless told) over six state
spaces, each a constructor argument of `ISSAgent`:

- `learned`: the paper's segmentation, growing as it learns (policies A and B);
- `grid319`: the predecessor's 319 fixed states (`FixedStates(Grid319())`);
- `frozen`: a partition learned for `freeze_after` trials, then frozen (`FrozenStates`), with
  values learned afresh on it;
- `policy B only`: the segmentation with policy A switched off (`variance_threshold` = 1e9), so
  states split only where one primitive led both to the goal and elsewhere;
- `reactive`: the reactive shooter's choices as the states (`FixedStates(ControllerPartition(
  FeatureController(), 7))`): seven states that cut exactly where that controller's action
  changes, so the values have only to learn which primitive each state names;
- `positions`: 20 hand-chosen axis-aligned states, the ball's and the goal's image x in three bins
  each and the ball near or far (`FixedStates(PositionGrid())`): a coarse grid of the features
  those choices turn on, without the controller's rule.

With `cut_support`, each run also records its control steps and reports the axis cuts that its
own returns support (`issrl.segmentation.cut_support`): which states the experience of that
run's policy points to.

If the values over a fixed or frozen partition learn where the growing one does not, the
partition's growth is what fails; if they learn over the reactive states and not over any
other, states that cut where the action changes are what the learner lacks; if they fail there
too, the values or the exploration fail.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

import issrl
from issrl.agent import ISSAgent
from issrl.baselines import ControllerPartition, Grid319, PositionGrid
from issrl.envs.car import Primitive
from issrl.envs.reactive import FeatureController
from issrl.envs.soccer import START_PRESETS
from issrl.experiments.config import LEARNERS, ShootConfig
from issrl.experiments.cut_support import StepRecorder
from issrl.learner import FixedStates, FrozenStates, SegmentedStates
from issrl.segmentation.cut_support import CRITERIA, SupportedCut, supported_cuts

__all__ = ["SWAPS", "GreedyTrace", "SwapResult", "greedy_trace", "swap_agent", "swap_run",
           "swap_table"]

SWAPS = ("learned", "grid319", "frozen", "policy B only", "reactive", "positions")


@dataclass(frozen=True)
class GreedyTrace:
    """What the greedy policy of a trained agent does over seeded trials (no learning, no exploration).

    Attributes:
        success: share of trials that scored.
        state_changes: median state changes per trial (each is a decision of the macro policy).
        revisits: median changes per trial back into the state just left (dithering at a border).
        q_margin: median gap between the best and the second-best offered action at the
            decisions: near 0, the greedy choice is noise.
        end_reasons: trials per end ("goal", "out_of_play", "time limit").
    """

    success: float
    state_changes: float
    revisits: float
    q_margin: float
    end_reasons: dict[str, int]


@dataclass(frozen=True)
class SwapResult:
    """One swap run: success over the last `window` trials, states at the end, splits by policy,
    and the trace of its greedy policy afterwards."""

    swap: str
    seed: int
    trials: int
    success: float
    states: int
    splits_a: int
    splits_b: int
    greedy: GreedyTrace
    cuts: tuple[SupportedCut, ...] = ()
    """The axis cuts the run's own returns support, best first (only with `cut_support`)."""


def _check_names(swap: str, start: str, learner: str) -> None:
    if swap not in SWAPS:
        raise ValueError(f"unknown swap {swap!r}; known: {list(SWAPS)}")
    if start not in START_PRESETS:
        raise ValueError(f"unknown start {start!r}; known: {list(START_PRESETS)}")
    if learner not in LEARNERS:
        raise ValueError(f"unknown learner {learner!r}; known: {list(LEARNERS)}")


def swap_agent(swap: str, env: gym.Env, seed: int, start: str = "easy", learner: str = "iss-primitive",
               freeze_after: int = 100, settings: Mapping[str, Any] | None = None) -> ISSAgent:
    """The named `learner` for `env` over the state space named `swap` (one of `SWAPS`), untrained
    (a `frozen` partition is learned first, for `freeze_after` trials of `env`); `settings` are
    `ISSConfig` fields set over the learner's (as `issrl shoot --set agent.NAME=VALUE`)."""
    _check_names(swap, start, learner)
    overrides = dict(settings or {})
    if swap == "policy B only":
        overrides["variance_threshold"] = 1e9
    config = ShootConfig(learner=learner, start=start, agent=overrides).agent_config()
    states = None
    if swap == "grid319":
        states = FixedStates(Grid319())
    elif swap == "reactive":
        states = FixedStates(ControllerPartition(FeatureController(), n_states=len(Primitive)))
    elif swap == "positions":
        states = FixedStates(PositionGrid())
    elif swap == "frozen":
        partition = ISSAgent(env.observation_space, env.action_space, config=config, seed=seed)
        partition.train(env, freeze_after)
        states = FrozenStates(partition.states_)  # type: ignore[arg-type]
    return ISSAgent(env.observation_space, env.action_space, config=config, seed=seed, states=states)


def swap_run(
    swap: str, seed: int, trials: int, freeze_after: int = 100, window: int = 200, greedy_trials: int = 100,
    start: str = "easy", learner: str = "iss-primitive", settings: Mapping[str, Any] | None = None,
    cut_support: str | None = None, cut_cells: int = 20,
) -> SwapResult:
    """Train the named `learner` (with `settings` over its own, as in `swap_agent`) on `start`
    starts over the state space named `swap` (one of `SWAPS`), then trace its greedy policy over
    `greedy_trials` other seeded trials. With `cut_support` ("fit" or "gain"), the training
    trials' control steps are recorded and the axis cuts their returns support are grown, up to
    `cut_cells` cells (`issrl.segmentation.cut_support.supported_cuts`), under the learner's own
    rewards per control step (`ISSConfig.step_rewards`)."""
    if trials < 1 or freeze_after < 1 or window < 1:
        raise ValueError(f"trials={trials}, freeze_after={freeze_after} and window={window} must be positive")
    _check_names(swap, start, learner)
    if cut_support is not None and cut_support not in CRITERIA:
        raise ValueError(f"cut_support={cut_support!r} is not one of {list(CRITERIA)}")
    env = gym.make(issrl.SOCCER_ENV_ID, start=start)
    try:
        agent = swap_agent(swap, env, seed, start, learner, freeze_after, settings)
        recorder = StepRecorder(env) if cut_support is not None else None
        # A learner without rewards per control step fails here, before the measured training.
        returns = agent.config.step_rewards() if recorder is not None else {}
        log = agent.train(env if recorder is None else recorder, trials)
        greedy = greedy_trace(agent, env, greedy_trials)
    finally:
        env.close()
    cuts: tuple[SupportedCut, ...] = ()
    if recorder is not None:
        steps = recorder.steps(**returns)
        cuts = tuple(supported_cuts(steps, agent.n_primitives, cut_cells, cut_support))
    # A frozen partition counts its own splits too: none.
    splits = agent.states_.splits if isinstance(agent.states_, SegmentedStates) else {"A": 0, "B": 0}
    return SwapResult(
        swap, seed, trials, float(np.mean(log.success[-window:])), int(log.n_states[-1]), splits["A"], splits["B"], greedy,
        cuts,
    )


def greedy_trace(agent: ISSAgent, env: gym.Env, trials: int, first_seed: int = 10_000) -> GreedyTrace:
    """Run `agent.act` greedily for `trials` seeded trials (seeds `first_seed` on) and trace it.

    Ties are broken with the agent's own generator, so trace an agent after its training."""
    if trials < 1:
        raise ValueError(f"trials={trials!r} must be at least 1")
    goals, changes, revisits, margins = 0, [], [], []
    ends: dict[str, int] = {}
    for k in range(trials):
        obs, _ = env.reset(seed=first_seed + k)
        agent.reset_policy()
        previous, state = None, agent.classify(obs)
        margins.append(_margin(agent, state, obs))
        changed = back = 0
        while True:
            obs, reward, terminated, truncated, info = env.step(agent.act(obs))
            now = agent.classify(obs)
            if now != state:
                changed += 1
                back += int(now == previous)
                previous, state = state, now
                margins.append(_margin(agent, state, obs))
            if terminated or truncated:
                break
        scored = terminated and float(reward) > 0.0
        goals += int(scored)
        reason = info.get("end_reason") or ("goal" if scored else "terminated" if terminated else "time limit")
        ends[reason] = ends.get(reason, 0) + 1
        changes.append(changed)
        revisits.append(back)
    finite = [m for m in margins if np.isfinite(m)]
    return GreedyTrace(goals / trials, float(np.median(changes)), float(np.median(revisits)),
                       float(np.median(finite)) if finite else float("nan"), ends)


def _margin(agent: ISSAgent, state: int, obs: np.ndarray) -> float:
    """Best minus second-best value of the actions offered in `state` at `obs`."""
    s = np.asarray(obs, dtype=np.float64)
    values = np.sort(agent.values_.q[state, agent.actions_.columns(agent.values_, state, s)])
    return float(values[-1] - values[-2]) if len(values) > 1 else float("inf")


def _end_shares(runs: Sequence[SwapResult]) -> dict[str, float]:
    """How the greedy trials of all `runs` ended: each end reason's share, most common first."""
    totals: dict[str, int] = {}
    for run in runs:
        for reason, count in run.greedy.end_reasons.items():
            totals[reason] = totals.get(reason, 0) + count
    trials = sum(totals.values())
    return {reason: count / trials for reason, count in sorted(totals.items(), key=lambda item: -item[1])}


def swap_table(results: Sequence[SwapResult]) -> list[dict[str, object]]:
    """Per swap: the seeds' success (and their median), states and splits, the greedy trace's
    medians and how its trials ended (shares over all seeds), in `SWAPS` order."""
    rows = []
    for swap in SWAPS:
        runs = [r for r in results if r.swap == swap]
        if runs:
            rows.append({
                "swap": swap, "seeds": [r.seed for r in runs], "success": [r.success for r in runs],
                "median": float(np.median([r.success for r in runs])), "states": [r.states for r in runs],
                "splits A / B": [(r.splits_a, r.splits_b) for r in runs],
                "greedy": float(np.median([r.greedy.success for r in runs])),
                "state changes": float(np.median([r.greedy.state_changes for r in runs])),
                "revisits": float(np.median([r.greedy.revisits for r in runs])),
                "q margin": float(np.median([r.greedy.q_margin for r in runs])),
                "ends": _end_shares(runs),
            })
    return rows

"""Swap experiments: which part of the learner fails (docs/research-log.md, "Diagnosis").

A named learner's macro actions and values (`iss-persist-time` unless told) are run on soccer
starts (`easy` unless told) over six state spaces, each a strategy of `ISSConfig.states`:

- `learned`: the learner's own state space, growing as it learns;
- `grid319`: the predecessor's 319 fixed states (`FixedGridConfig(Grid319())`);
- `frozen`: a state space learned for `freeze_after` trials, then frozen (a fixed partition that
  classifies as it did), with values learned afresh on it;
- `policy B only`: the paper's segmentation split by policy B alone (`split_by = ["reward"]`,
  `variance_threshold` = 1e9), so states split only where one primitive led both to the goal and
  elsewhere (a learner over another strategy is refused);
- `reactive`: the reactive shooter's choices as the states (`ControllerPartition(
  FeatureController(), 7)`): seven states that cut exactly where that controller's action
  changes, so the values have only to learn which primitive each state names;
- `positions`: 20 hand-chosen axis-aligned states, the ball's and the goal's image x in three bins
  each and the ball near or far (`PositionGrid()`): a coarse grid of the features those choices
  turn on, without the controller's rule.

With `cut_support`, each run also records its control steps and reports the axis cuts that its
own returns support (`issrl.segmentation.cut_support`): which states the experience of that
run's policy points to.

Over the fixed partitions the actions are primitives (eq. 2 has no local models there to drive by).
If the values over a fixed or frozen partition learn where the growing one does not, the
partition's growth is what fails; if they learn over the reactive states and not over any
other, states that cut where the action changes are what the learner lacks; if they fail there
too, the values or the exploration fail.

Run: `python -m research.diagnosis --seeds 0 1 2 3 4 --trials 600 --start easy` (`--help`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import gymnasium as gym
import numpy as np

import issrl
from issrl.baselines import Grid319
from issrl.envs.car import Primitive
from issrl.envs.reactive import FeatureController
from issrl.envs.soccer import START_PRESETS
from issrl.experiments.config import ShootConfig, parse_settings
from issrl.learner import LEARNERS, FixedGridConfig, ISSAgent, SegmentedStates, TimeRewards
from issrl.segmentation.cut_support import CRITERIA, SupportedCut, supported_cuts
from research.partitions import ControllerPartition, PositionGrid
from research.step_recorder import StepRecorder

__all__ = ["SWAPS", "FrozenPartition", "GreedyTrace", "SwapResult", "greedy_trace", "main", "swap_agent", "swap_run",
           "swap_table"]

DEFAULT_LEARNER = "iss-persist-time"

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


class FrozenPartition:
    """A trained agent's state space as a fixed partition: it classifies as the agent does."""

    def __init__(self, agent: ISSAgent) -> None:
        self.agent = agent

    @property
    def n_states(self) -> int:
        return self.agent.n_states

    def state(self, observation: np.ndarray) -> int:
        return self.agent.classify(observation)


def swap_agent(swap: str, env: gym.Env, seed: int, start: str = "easy", learner: str = DEFAULT_LEARNER,
               freeze_after: int = 100, settings: Mapping[str, Any] | None = None) -> ISSAgent:
    """The named `learner` for `env` over the state space named `swap` (one of `SWAPS`), untrained
    (a `frozen` partition is learned first, for `freeze_after` trials of `env`); `settings` are
    the learner's settings over its own, as nested tables (as `issrl shoot --set agent.PART.NAME=VALUE`)."""
    _check_names(swap, start, learner)
    shoot = ShootConfig(learner=learner, start=start, agent=dict(settings or {}))
    if swap == "policy B only":
        if shoot.agent_config().states.strategy != "segmentation":
            raise ValueError(f"the swap 'policy B only' splits the paper's segmentation; {learner} learns over "
                             f"states.strategy={shoot.agent_config().states.strategy!r}")
        shoot = shoot.with_overrides({"agent.states.split_by": ["reward"], "agent.states.variance_threshold": 1e9})
    config, facts = shoot.agent_config(), shoot.task_facts
    partition: Any = None
    if swap == "grid319":
        partition = Grid319()
    elif swap == "reactive":
        partition = ControllerPartition(FeatureController(), n_states=len(Primitive))
    elif swap == "positions":
        partition = PositionGrid()
    elif swap == "frozen":
        trained = ISSAgent(env.observation_space, env.action_space, config=config, task=facts, seed=seed)
        trained.train(env, freeze_after)
        partition = FrozenPartition(trained)
    if partition is not None:
        config = replace(config, states=FixedGridConfig(partition), actions=replace(config.actions, mode="primitive"))
    return ISSAgent(env.observation_space, env.action_space, config=config, task=facts, seed=seed)


def swap_run(
    swap: str, seed: int, trials: int, freeze_after: int = 100, window: int = 200, greedy_trials: int = 100,
    start: str = "easy", learner: str = DEFAULT_LEARNER, settings: Mapping[str, Any] | None = None,
    cut_support: str | None = None, cut_cells: int = 20,
) -> SwapResult:
    """Train the named `learner` (with `settings` over its own, as in `swap_agent`) on `start`
    starts over the state space named `swap` (one of `SWAPS`), then trace its greedy policy over
    `greedy_trials` other seeded trials. With `cut_support` ("fit" or "gain"), the training
    trials' control steps are recorded and the axis cuts their returns support are grown, up to
    `cut_cells` cells (`issrl.segmentation.cut_support.supported_cuts`), under the learner's own
    rewards per control step (`TimeRewards`)."""
    if trials < 1 or freeze_after < 1 or window < 1:
        raise ValueError(f"trials={trials}, freeze_after={freeze_after} and window={window} must be positive")
    _check_names(swap, start, learner)
    if cut_support is not None and cut_support not in CRITERIA:
        raise ValueError(f"cut_support={cut_support!r} is not one of {list(CRITERIA)}")
    env = gym.make(issrl.SOCCER_ENV_ID, start=start)
    try:
        agent = swap_agent(swap, env, seed, start, learner, freeze_after, settings)
        recorder = StepRecorder(env) if cut_support is not None else None
        rewards = agent.config.values.rewards
        # A learner without rewards per control step fails here, before the measured training.
        if recorder is not None and not isinstance(rewards, TimeRewards):
            raise ValueError(f"cut_support rates returns per control step: {learner} has values.rewards.scheme="
                             f"{rewards.scheme!r}, not 'time'")
        log = agent.train(env if recorder is None else recorder, trials)
        greedy = greedy_trace(agent, env, greedy_trials)
    finally:
        env.close()
    cuts: tuple[SupportedCut, ...] = ()
    if recorder is not None:
        assert isinstance(rewards, TimeRewards)
        steps = recorder.steps(rewards.gamma, rewards.step_cost, rewards.goal, rewards.failure)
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


def main(argv: Sequence[str] | None = None) -> int:
    """`python -m research.diagnosis`: the swap runs in parallel, their table and the cut support."""
    import argparse

    import joblib
    from rich.console import Console
    from rich.table import Table

    from issrl.envs.features import FEATURE_NAMES

    parser = argparse.ArgumentParser(prog="python -m research.diagnosis", description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2, 3, 4], help="seeds (default: 0-4)")
    parser.add_argument("--trials", type=int, default=600, help="trials per run (default: 600)")
    parser.add_argument("--start", choices=START_PRESETS, default="easy", help="start preset (default: easy)")
    parser.add_argument("--learner", choices=list(LEARNERS), default=DEFAULT_LEARNER,
                        help=f"the named learner whose values and actions run over each state space (default: {DEFAULT_LEARNER})")
    parser.add_argument("--swaps", nargs="+", choices=SWAPS, default=list(SWAPS), metavar="SWAP",
                        help=f"state spaces (default: all of {', '.join(SWAPS)})")
    parser.add_argument("--freeze-after", dest="freeze_after", type=int, default=100,
                        help="trials the frozen partition is learned for (default: 100)")
    parser.add_argument("--window", type=int, default=200, help="trials at the end the success is counted over (default: 200)")
    parser.add_argument("--greedy-trials", dest="greedy_trials", type=int, default=100,
                        help="greedy trials traced after training (default: 100)")
    parser.add_argument("--set", action="append", default=[], metavar="agent.PART.NAME=VALUE",
                        help="a setting of the learner over the named one's, e.g. --set agent.values.alpha=0.1")
    parser.add_argument("--cut-support", dest="cut_support", choices=CRITERIA, default=None,
                        help="also grow, from each run's own control steps, the axis cuts its returns support: "
                             "'fit' (the returns differ) or 'gain' (the best primitives differ)")
    parser.add_argument("--cut-cells", dest="cut_cells", type=int, default=20,
                        help="cells the supported cuts may make at most (default: 20, PositionGrid's states)")
    parser.add_argument("--jobs", type=int, default=2, help="parallel processes (default: 2)")
    args = parser.parse_args(argv)
    if min(args.seeds) < 0 or args.freeze_after < 1 or args.cut_cells < 1:
        parser.error(f"--seeds {args.seeds} must be non-negative, --freeze-after and --cut-cells positive")
    try:
        given = parse_settings(args.set)
        if any(not name.startswith("agent.") for name in given):
            raise ValueError(f"--set {sorted(given)}: the swap runs take the learner's settings only, agent.PART.NAME=VALUE")
        settings = ShootConfig(learner=args.learner).with_overrides(given).agent
    except ValueError as exc:
        parser.error(str(exc))
    console = Console()
    jobs = [(swap, seed) for swap in SWAPS if swap in args.swaps for seed in args.seeds]
    with console.status(f"{len(jobs)} swap runs of {args.trials} {args.start} trials on {args.jobs} process(es)"):
        results = joblib.Parallel(n_jobs=args.jobs)(
            joblib.delayed(swap_run)(
                swap, seed, args.trials, args.freeze_after, args.window, args.greedy_trials, args.start, args.learner,
                settings, args.cut_support, args.cut_cells,
            )
            for swap, seed in jobs
        )
    learner = args.learner + "".join(f" {pair}" for pair in args.set)
    table = Table(title=f"{args.start} starts, {learner}, success over the last {args.window} of {args.trials} trials")
    table.add_column("state space", no_wrap=True, min_width=13)
    for column in ("success", "per seed", "states", "splits A/B", "greedy", "changes", "back", "Q margin", "greedy ends"):
        table.add_column(column)
    for row in swap_table(results):
        table.add_row(row["swap"], f"{100 * row['median']:.1f} %", " ".join(f"{100 * v:.0f}" for v in row["success"]),
                      f"{min(row['states'])}-{max(row['states'])}",
                      " ".join(f"{a}/{b}" for a, b in row["splits A / B"]), f"{100 * row['greedy']:.0f} %",
                      f"{row['state changes']:.0f}", f"{row['revisits']:.0f}", f"{row['q margin']:.3f}",
                      " ".join(f"{reason} {100 * share:.0f} %" for reason, share in row["ends"].items()))
    console.print("success: median over seeds (and per seed, %); greedy: the trained values' greedy policy on other "
                  "seeds, its state changes and changes back into the state just left per trial, and the best minus "
                  "the second-best Q at its decisions (medians over seeds), and how its trials ended (over all seeds)")
    console.print(table)
    if args.cut_support is not None:
        console.print(f"cuts each run's own returns support ({args.cut_support}, up to {args.cut_cells} cells), best "
                      "first, with the cross-validated improvement and the cells after it:")
        for result in results:
            cuts = "; ".join(f"{FEATURE_NAMES[c.feature]} {c.threshold:.3f} (+{c.improvement:.0f}, {c.cells})"
                             for c in result.cuts)
            console.print(f"  {result.swap} seed {result.seed}: {cuts or 'none'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

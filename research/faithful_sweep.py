"""A coordinate sweep of the paper's free thresholds for `iss-faithful` on seeds held apart from
the tables' (docs/research-log.md F44): the paper names no values for policy A's variance
threshold, the merge radius of 4.1 or the least data a region keeps, so a fair reproduction
chooses them. Each stage varies one setting over its grid, the others at the best found so far,
and keeps the value with the highest mean success over the last 200 trials of every task and seed
(ties: the earlier value, the named learner's first); every run is an `issrl shoot` run folder,
reused when done.

    python -m research.faithful_sweep --starts paper easy --seeds 200 201 --jobs 2
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from joblib import Parallel, delayed

from issrl.experiments.config import ShootConfig
from issrl.experiments.runner import run_shoot

GRIDS: dict[str, tuple[float, ...]] = {
    "variance_threshold": (0.2, 25.0, 100.0, 400.0),
    "eps": (0.1, 0.2),
    "min_region_data": (30, 100),
}
"""The settings of `states` swept, in stage order; each grid's first value is the named learner's.
One cell's residual variances on `paper` starts are 20-110 (weighted units^2 / s^2), so 400 is
policy B alone at first."""


@dataclass(frozen=True)
class Point:
    """One setting of the swept thresholds and what its runs scored."""

    settings: tuple[tuple[str, float], ...]
    success: tuple[tuple[float, ...], ...]
    """Per task, per seed: the share of successes over the last `window` trials."""
    states: tuple[tuple[int, ...], ...]
    """Per task, per seed: the states at the end."""

    @property
    def mean(self) -> float:
        """The score: success over every task and seed."""
        return float(np.mean(self.success))


def _run(base: ShootConfig, settings: dict[str, float], seed: int, out: Path, window: int) -> tuple[float, int]:
    config = base.with_overrides({f"agent.states.{name}": value for name, value in settings.items()})
    rows = run_shoot(config, seed, out, resume=True).metrics
    return float(np.mean([row["success"] for row in rows[-window:]])), int(rows[-1]["states"])


def sweep(bases: Sequence[ShootConfig], seeds: Sequence[int], out: Path, jobs: int = 2, window: int = 200,
          grids: dict[str, tuple[float, ...]] = GRIDS) -> tuple[dict[str, float], list[Point]]:
    """The best settings found stage by stage over the tasks `bases`, and every point measured in
    the order measured."""
    best = {name: grid[0] for name, grid in grids.items()}
    measured: dict[tuple[tuple[str, float], ...], Point] = {}
    runs = [(base, seed) for base in bases for seed in seeds]
    for name, grid in grids.items():
        candidates = [{**best, name: value} for value in grid]
        todo = [c for c in candidates if tuple(c.items()) not in measured]
        results = Parallel(n_jobs=jobs)(delayed(_run)(base, c, seed, out, window) for c in todo for base, seed in runs)
        for i, c in enumerate(todo):
            mine = np.array(results[i * len(runs):(i + 1) * len(runs)]).reshape(len(bases), len(seeds), 2)
            measured[tuple(c.items())] = Point(tuple(c.items()), tuple(map(tuple, mine[..., 0].tolist())),
                                               tuple(tuple(int(n) for n in task) for task in mine[..., 1]))
        scores = [measured[tuple(c.items())].mean for c in candidates]
        best = candidates[int(np.argmax(scores))]
    return best, list(measured.values())


def table(points: Sequence[Point], tasks: Sequence[str], seeds: Sequence[int]) -> str:
    """The points as a markdown table: the settings, then per task the success per seed (%) and
    the states, then the score."""
    names = [name for name, _ in points[0].settings]
    per_task = [f"`{task}`: success, seeds {', '.join(map(str, seeds))} (%); states" for task in tasks]
    lines = [f"| {' | '.join(names + per_task)} | mean (%) |", "|" + "---|" * (len(names) + len(tasks) + 1)]
    for p in points:
        cells = [f"{v:g}" for _, v in p.settings]
        cells += [f"{', '.join(f'{100 * s:.1f}' for s in success)}; {', '.join(map(str, states))}"
                  for success, states in zip(p.success, p.states, strict=True)]
        lines.append(f"| {' | '.join(cells)} | {100 * p.mean:.1f} |")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m research.faithful_sweep", description=__doc__.split("\n\n")[0])
    parser.add_argument("--starts", nargs="+", default=["paper", "easy"])
    parser.add_argument("--condition", default="simulation")
    parser.add_argument("--seeds", type=int, nargs="+", default=[200, 201])
    parser.add_argument("--trials", type=int, default=1500)
    parser.add_argument("--window", type=int, default=200, help="trials at the end whose success is scored")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", type=Path, default=Path("runs/faithful-sweep"))
    args = parser.parse_args(argv)
    bases = [ShootConfig(learner="iss-faithful", start=start, condition=args.condition, trials=args.trials)
             for start in args.starts]
    best, points = sweep(bases, args.seeds, args.out, args.jobs, min(args.window, args.trials))
    print(table(points, args.starts, args.seeds))
    print("best: " + ", ".join(f"{name}={value:g}" for name, value in best.items()))


if __name__ == "__main__":
    main()

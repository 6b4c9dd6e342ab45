"""A long run's memory: resident memory every 1,000 trials of one learner on the soccer task.

Usage: python benchmarks/soak.py [--learner iss] [--start easy] [--trials 10000] [--every 1000]
                                 [--png soak.png]

One seeded run (the learner of `issrl shoot --learner L`, in this process, no run folder), printing
after every `--every` trials the resident memory of this process (Linux: /proc/self/statm), the
data stored, the states and the success over those trials; with `--png` the memory and data
curves are drawn. The data store is capped (`SegmentationConfig.max_data`), so after it fills, memory
should flatten: what grows without bound is a leak.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

import numpy as np

from issrl.experiments.config import DEFAULT_LEARNER, ShootConfig
from issrl.learner import LEARNERS, ISSAgent


def resident_mb() -> float:
    """This process's resident memory in MB (Linux)."""
    with open("/proc/self/statm") as handle:
        pages = int(handle.read().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE") / 1e6


def soak(learner: str, start: str, trials: int, every: int, seed: int = 0) -> list[dict[str, float]]:
    """Rows (trials done, resident MB, data, states, success over the block) every `every` trials."""
    config = ShootConfig(learner=learner, start=start, trials=trials)
    env = config.make_env()
    agent = ISSAgent(env.observation_space, env.action_space, config=config.agent_config(), task=config.task_facts,
                     seed=seed)
    rows = []
    for done in range(every, trials + 1, every):
        log = agent.train(env, every, reset_options=config.reset_options)
        rows.append({"trials": done, "resident_mb": resident_mb(), "data": agent.n_data, "states": agent.n_states,
                     "success": float(np.mean(log.success))})
        print(f"{done:>7,} trials: {rows[-1]['resident_mb']:7.1f} MB resident, {agent.n_data:>7,} data, "
              f"{agent.n_states:>4} states, success {100 * rows[-1]['success']:5.1f} % over the last {every:,}", flush=True)
    env.close()
    return rows


def plot(rows: list[dict[str, float]], png: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    trials = [r["trials"] for r in rows]
    fig, memory = plt.subplots(figsize=(7, 3.5))
    memory.plot(trials, [r["resident_mb"] for r in rows], "o-", color="tab:blue")
    memory.set_xlabel("trials")
    memory.set_ylabel("resident memory (MB)", color="tab:blue")
    data = memory.twinx()
    data.plot(trials, [r["data"] for r in rows], "s--", color="tab:orange")
    data.set_ylabel("data stored", color="tab:orange")
    memory.set_title(title)
    fig.tight_layout()
    fig.savefig(png, dpi=100)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--learner", choices=list(LEARNERS), default=DEFAULT_LEARNER)
    parser.add_argument("--start", default="easy")
    parser.add_argument("--trials", type=int, default=10_000)
    parser.add_argument("--every", type=int, default=1_000)
    parser.add_argument("--png", type=Path)
    args = parser.parse_args()
    rows = soak(args.learner, args.start, args.trials, args.every)
    if args.png is not None:
        plot(rows, args.png, f"{args.learner}, {args.start} starts: memory over {args.trials:,} trials")
        print(f"wrote {args.png}")


if __name__ == "__main__":
    main()

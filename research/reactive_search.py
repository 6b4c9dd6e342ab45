"""What a policy search reaches over the reactive shooter's states, where Q-learning settles near 0.6.

Usage: python -m research.reactive_search [--start paper] [--trials 1500] [--search-trials 1300]
       [--batch 5] [--seeds 0 1 2 ...] [--jobs 2]

`research.policy_search.RacingSearch` over `ControllerPartition(FeatureController(), 7)`, the states
`python -m research.diagnosis --swaps reactive` gives the learner's values (docs/research-log.md, "Over the reactive states the
values settle below the reactive policy"): it searches for `--search-trials` trials and keeps its
policy for the rest. Printed per seed: success over the last 200 trials, the kept policy's success
over the 100 starts `research.diagnosis` traces greedy policies on (seeds 10,000 on), and the policy (one
primitive per state; states the shooter never names keep 0); then medians, and both over the
shooter's own success on those 100 starts.
"""

from __future__ import annotations

import argparse
import statistics

import gymnasium as gym
import numpy as np
from joblib import Parallel, delayed

import issrl
from research.partitions import ControllerPartition
from research.policy_search import RacingSearch
from issrl.envs.car import Primitive
from issrl.envs.reactive import FeatureController
from issrl.experiments.calibration import success_rate

GREEDY_FIRST_SEED, GREEDY_TRIALS, WINDOW = 10_000, 100, 200


def search(seed: int, start: str, trials: int, search_trials: int, batch: int) -> tuple[float, float, list[int]]:
    """(success over the last 200 trials, the kept policy's success on the greedy starts, the policy)."""
    env = gym.make(issrl.SOCCER_ENV_ID, start=start)
    partition = ControllerPartition(FeatureController(), n_states=len(Primitive))
    racing = RacingSearch(partition.state, partition.n_states, len(Primitive), batch=batch,
                          search_trials=search_trials, seed=seed)
    outcomes = racing.train(env, trials)
    greedy = [racing.run_trial(env, racing.policy_, GREEDY_FIRST_SEED + k) for k in range(GREEDY_TRIALS)]
    env.close()
    return float(np.mean(outcomes[-WINDOW:])), float(np.mean(greedy)), racing.policy_.tolist()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--start", default="paper")
    parser.add_argument("--trials", type=int, default=1500)
    parser.add_argument("--search-trials", type=int, default=1300)
    parser.add_argument("--batch", type=int, default=5)
    parser.add_argument("--seeds", type=int, nargs="+", default=list(range(10)))
    parser.add_argument("--jobs", type=int, default=1)
    args = parser.parse_args()
    runs = Parallel(n_jobs=args.jobs)(
        delayed(search)(seed, args.start, args.trials, args.search_trials, args.batch) for seed in args.seeds
    )
    for seed, (last, greedy, policy) in zip(args.seeds, runs):
        print(f"seed {seed}: last {WINDOW} {100 * last:.1f} %, kept policy {100 * greedy:.0f} % on the greedy starts, policy {policy}")
    own = success_rate("reactive", args.start, GREEDY_TRIALS, seed=GREEDY_FIRST_SEED).successes / GREEDY_TRIALS
    last_median = statistics.median(r[0] for r in runs)
    greedy_median = statistics.median(r[1] for r in runs)
    print(f"median: last {WINDOW} {100 * last_median:.2f} %, kept policy {100 * greedy_median:.1f} %; "
          f"the shooter on the greedy starts {100 * own:.0f} %")


if __name__ == "__main__":
    main()

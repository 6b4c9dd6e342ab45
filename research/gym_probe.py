"""The default learner on a Gymnasium task over ten seeds, judged by a success rule given to it
(docs/research-log.md F43): the median episodes to 80 % of 20 reaching a terminal state, and the
mean return of the last 100 episodes.

    python -m research.gym_probe MountainCar-v0 --rule 'return>=-110' --first-seed 10
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence

import gymnasium as gym
import numpy as np

from issrl import ISSAgent, TaskFacts
from issrl.experiments.compare_report import trials_to_success


def probe(env_id: str, rule: str | None, seeds: Sequence[int], episodes: int) -> tuple[list[float], list[float]]:
    """Per seed: the episodes until 80 % of 20 terminated, and the mean return of the last 100."""
    to_80, returns = [], []
    for seed in seeds:
        env = gym.make(env_id)
        agent = ISSAgent(env.observation_space, env.action_space, seed=seed, task=TaskFacts(success_when=rule))
        log = agent.train(env, episodes)
        terminated = np.array(log.steps) < env.spec.max_episode_steps
        to_80.append(trials_to_success(terminated.astype(float), 0.8))
        returns.append(float(np.mean(log.env_return[-100:])))
    return to_80, returns


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m research.gym_probe", description=__doc__.split("\n\n")[0])
    parser.add_argument("env_id")
    parser.add_argument("--rule", default=None, help="TaskFacts.success_when (unset: the environment's)")
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--episodes", type=int, default=500)
    args = parser.parse_args(argv)
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    to_80, returns = probe(args.env_id, args.rule, seeds, args.episodes)
    print(f"{args.env_id} rule {args.rule}: episodes to 80 % terminated {to_80}, median {np.median(to_80)}; "
          f"return of the last 100 {np.mean(returns):.1f}")


if __name__ == "__main__":
    main()

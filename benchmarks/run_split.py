"""Where the time of one training run goes: the environment's steps against the learner's work.

Usage: python benchmarks/run_split.py [--learner iss] [--start paper] [--trials N] [--repeats R]

One seeded `issrl shoot`-style run of the named learner (`issrl.experiments.config.LEARNERS`) on
the soccer task; a wrapper times every `env.step` and `env.reset`, and the rest of the wall time
is the learner's (classifying, storing, splitting, choosing, updating, planning). Printed: per
repeat, seconds of environment and of learner, and the learner's time per control step over the
environment's (the learner issue's target: at most 1). Medians over repeats; both parts are
measured in the same run, so the ratio holds on a loaded machine better than either time.
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym

from issrl.experiments.config import DEFAULT_LEARNER, ShootConfig
from issrl.learner import LEARNERS, ISSAgent


class TimedEnv(gym.Wrapper):
    """Adds the seconds spent in `step` and `reset` of the wrapped environment."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.seconds = 0.0
        self.steps = 0

    def step(self, action):
        start = time.perf_counter()
        result = self.env.step(action)
        self.seconds += time.perf_counter() - start
        self.steps += 1
        return result

    def reset(self, **kwargs):
        start = time.perf_counter()
        result = self.env.reset(**kwargs)
        self.seconds += time.perf_counter() - start
        return result


def split(learner: str, start: str, trials: int, seed: int) -> tuple[float, float, int]:
    """(environment seconds, learner seconds, control steps) of one run."""
    config = ShootConfig(learner=learner, start=start, trials=trials)
    env = TimedEnv(config.make_env())
    agent = ISSAgent(env.observation_space, env.action_space, config=config.agent_config(), task=config.task_facts,
                     seed=seed)
    begin = time.perf_counter()
    agent.train(env, trials, reset_options=config.reset_options)
    total = time.perf_counter() - begin
    return env.seconds, total - env.seconds, env.steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--learner", choices=list(LEARNERS), default=DEFAULT_LEARNER)
    parser.add_argument("--start", default="paper")
    parser.add_argument("--trials", type=int, default=300)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    ratios = []
    for seed in range(args.repeats):
        env_s, learner_s, steps = split(args.learner, args.start, args.trials, seed)
        ratios.append(learner_s / env_s)
        print(f"seed {seed}: {steps:,} steps, environment {env_s:.1f} s ({env_s / steps * 1e6:.0f} us/step), "
              f"learner {learner_s:.1f} s ({learner_s / steps * 1e6:.0f} us/step), learner / environment {ratios[-1]:.2f}")
    print(f"median learner / environment per step: {statistics.median(ratios):.2f} (target <= 1)")


if __name__ == "__main__":
    main()

"""Environment steps per second on one core, against gymnasium's MountainCar-v0 in the same run.

Usage: python benchmarks/env_speed.py [--steps N] [--repeats R]

Every environment is stepped unwrapped (no checker, no time limit), with a pre-drawn sequence
of uniform-random actions and a reset whenever a trial ends: the soccer task in each observation
mode (geometric features; features from the rendered camera image; the image itself) and
MountainCar-v0 as the reference. The figure printed is the median over the repeats; the ratios
compare medians measured in this same run. Image modes run a tenth of the steps.
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import numpy as np

import issrl


def steps_per_second(env: gym.Env, steps: int, seed: int) -> float:
    actions = np.random.default_rng(seed).integers(env.action_space.n, size=steps).tolist()
    env.reset(seed=seed)
    start = time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20_000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    envs = {
        "SoccerShoot geometric": (gym.make(issrl.SOCCER_ENV_ID).unwrapped, args.steps),
        "SoccerShoot image": (gym.make(issrl.SOCCER_ENV_ID, observation_mode="image").unwrapped, args.steps // 10),
        "SoccerShoot pixels": (gym.make(issrl.SOCCER_ENV_ID, observation_mode="pixels").unwrapped, args.steps // 10),
        "MountainCar-v0": (gym.make("MountainCar-v0").unwrapped, args.steps),
    }
    medians = {}
    for name, (env, steps) in envs.items():
        runs = [steps_per_second(env, steps, seed) for seed in range(args.repeats)]
        medians[name] = statistics.median(runs)
        print(f"{name:22s} median {medians[name]:9.0f} steps/s  (runs: {', '.join(f'{r:.0f}' for r in runs)})")
    reference = medians["MountainCar-v0"]
    print(f"ratio geometric / MountainCar = {medians['SoccerShoot geometric'] / reference:.3f}"
          "  (targets: >= 20,000 steps/s, ratio >= 0.2)")
    print(f"ratio image / MountainCar = {medians['SoccerShoot image'] / reference:.4f}, "
          f"image / geometric = {medians['SoccerShoot image'] / medians['SoccerShoot geometric']:.3f}"
          "  (target: image >= 2,000 steps/s)")


if __name__ == "__main__":
    main()

"""Per-step cost of the learner at 1k, 10k and 100k stored data (issue: target <= 2x per 10x data).

Usage: python benchmarks/learner_step.py [--steps N] [--repeats R]

One "step" is what `ISSAgent` does at every control step: classify the new sensor output (NN over
all representatives), store the observation with the merge rule (k-d tree per primitive) and check
it against its region's local model, and pick the primitive of the action in progress (eq. 2
toward a target state). The store is filled with random 5-D data (eps = 0.05 in the weighted
norm) split into 32 states, as in a long soccer run. As in a long run, most steps revisit known
sensor outputs: 90 % of the inputs lie within eps / 2 of a stored datum of the same primitive (a
merge), 10 % are new points (a registration). Figures are medians over repeats of the mean
microseconds per step.
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from issrl.learner import ISSAgent, ISSConfig, Macro, SegmentedStates


def filled_agent(n_data: int, seed: int = 0) -> ISSAgent:
    """An agent whose state space holds `n_data` random data in 32 states, each with local models.

    Random gradients misfit any linear model, so policy A (a tiny variance threshold) splits by
    2-means until the 32-state cap; every region's models are fitted on the way.
    """
    box = spaces.Box(low=np.array([-2, 0, -2, 0, -1.6]), high=np.array([2, 1, 2, 1, 1.6]), dtype=np.float64)
    config = ISSConfig.from_dict({"states": {"eps": 0.05, "variance_threshold": 1e-12, "min_region_data": 8,
                                             "max_states": 32, "split_by": ["prediction"]},
                                  "actions": {"mode": "paper"}})
    agent = ISSAgent(box, spaces.Discrete(7), config=config, seed=seed)
    agent.train(_NoTask(box), 0)  # builds the empty state space and values
    rng = np.random.default_rng(seed)
    seg = agent.states_.segmentation
    for s, m in zip(rng.uniform(box.low, box.high, size=(n_data, 5)), rng.integers(7, size=n_data)):
        seg.add(int(m), s, rng.normal(size=5))
    t = agent.states_.resegment(end_of_trial=False)
    if t is not None:
        agent.values_.transfer(t)
    return agent


class _NoTask(gym.Env):
    """The spaces of the benchmark's agent, for `train(env, 0)`; it is never stepped."""

    def __init__(self, box: spaces.Box) -> None:
        self.observation_space, self.action_space = box, spaces.Discrete(7)


def time_steps(agent: ISSAgent, steps: int, seed: int) -> float:
    rng = np.random.default_rng(seed)
    box = agent.observation_space
    states = agent.states_
    assert isinstance(states, SegmentedStates)
    seg = states.segmentation
    store = states.store
    revisit = rng.integers(store.n, size=steps)
    jitter = rng.normal(size=(steps, 5))
    jitter *= (0.25 * store.eps / np.linalg.norm(jitter, axis=1, keepdims=True)) / store.weights
    inputs = store.s[revisit] + jitter
    primitives = store.primitive[revisit].copy()
    new = rng.random(steps) < 0.1
    inputs[new] = rng.uniform(box.low, box.high, size=(int(new.sum()), 5))
    gradients = rng.normal(size=(steps, 5))
    target_state = 1
    macro = Macro(0, agent.n_primitives + target_state, inputs[0], states.representative(target_state).copy(),
                  states.local_models(0))
    start = time.perf_counter()
    for s, sdot, m in zip(inputs, gradients, primitives):
        state = seg.classify(s)
        seg.add(int(m), s, sdot, state)
        agent.actions_.primitive(macro, s, rng)
    return (time.perf_counter() - start) / steps * 1e6


def mountain_car_step_us(steps: int, seed: int) -> float:
    """Reference measured in the same run: microseconds per unwrapped MountainCar-v0 step."""
    env = gym.make("MountainCar-v0").unwrapped
    env.reset(seed=seed)
    actions = np.random.default_rng(seed).integers(3, size=steps).tolist()
    start = time.perf_counter()
    for action in actions:
        env.step(action)
    return (time.perf_counter() - start) / steps * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    medians = {}
    for n_data in (1_000, 10_000, 100_000):
        agent = filled_agent(n_data)
        runs = [time_steps(agent, args.steps, seed) for seed in range(args.repeats)]
        medians[n_data] = statistics.median(runs)
        print(f"{n_data:>7,} data: median {medians[n_data]:6.1f} us/step  (runs: {', '.join(f'{r:.1f}' for r in runs)})")
    reference = statistics.median(mountain_car_step_us(args.steps, seed) for seed in range(args.repeats))
    ratio = medians[10_000] / reference
    print(f"reference: MountainCar-v0 step {reference:.1f} us; learner step at 10k data = {ratio:.1f} env steps")
    print(f"growth per 10x data: {medians[10_000] / medians[1_000]:.2f}x (1k->10k), "
          f"{medians[100_000] / medians[10_000]:.2f}x (10k->100k)  (targets: <= 2x, < 100 us at 10k)")


if __name__ == "__main__":
    main()

"""Probe, not for main: each seed's record at its first split (the default learner), saved to /tmp/rec/SEED.npz.

    python research/drift/collect.py SEEDS...
"""
import sys, gymnasium as gym, numpy as np
from issrl import ISSAgent
for seed in map(int, sys.argv[1:]):
    env = gym.make("CartPole-v1")
    agent = ISSAgent(env.observation_space, env.action_space, seed=seed)
    log = agent.train(env, 500, callback=lambda trial, row: agent.n_states < 2)
    store = agent.states_.segmentation.store; n = store.n
    has = store.step_return_count[:n] > 0
    d = {"weights": store.weights, "episodes": len(log.env_return)}
    for m in (0, 1):
        rows = np.flatnonzero(has & (store.primitive[:n] == m))
        c = store.step_return_count[rows]
        d[f"x{m}"] = store.scaled(store.s[rows]); d[f"y{m}"] = store.step_return_sum[rows] / c; d[f"n{m}"] = c
    np.savez(f"/tmp/rec/{seed}.npz", **d)

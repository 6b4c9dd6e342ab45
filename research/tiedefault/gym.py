"""Probe, not for main (after F53): the default `iss` with OVERRIDES (JSON) on a Gymnasium task, its
constants from the environment (ISS_KNOWN_AFTER, ISS_TIE_VISITS). Per seed: the mean return of the
last 100 episodes, the episodes to a mean of 195 over 20, states and splits.

    python research/tiedefault/gym.py TASK OVERRIDES EPISODES SEEDS...
"""
import json
import sys

import gymnasium as gym
import numpy as np
from joblib import Parallel, delayed

from issrl import ISSAgent
from issrl.learner.named import named_learner

env_id, overrides, episodes = sys.argv[1], json.loads(sys.argv[2]), int(sys.argv[3])
seeds = [int(x) for x in sys.argv[4:]]


def one(seed):
    env = gym.make(env_id)
    agent = ISSAgent(env.observation_space, env.action_space, seed=seed, config=named_learner("iss", overrides))
    r = np.array(agent.train(env, episodes).env_return)
    means = np.convolve(r, np.ones(20) / 20, mode="valid")
    reached = np.flatnonzero(means >= 195)
    return seed, float(r[-100:].mean()), int(reached[0]) + 20 if len(reached) else None, agent.n_states, agent.states_.splits


out = Parallel(n_jobs=2)(delayed(one)(s) for s in seeds)
for seed, ret, t195, n, splits in out:
    print(env_id, seed, f"return {ret:.1f} to195 {t195} states {n} splits {splits}", flush=True)
print(env_id, "mean", round(float(np.mean([o[1] for o in out])), 1), flush=True)

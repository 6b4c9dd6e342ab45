"""Probe, not for main (F51): the default learner `iss` with OVERRIDES (JSON, as `named_learner`
takes them) on a Gymnasium task; the tie split's variables come from the environment (TIE_*,
ISS_OPTU, ISS_KNOWN). Prints per seed the mean return of the last 100 episodes, the episodes to
80 % of 20 terminated, the episodes to a mean return of 195 over 20, and the states.

    python research/tie/gym.py TASK OVERRIDES EPISODES SEEDS...
"""
import json
import sys

import gymnasium as gym
import numpy as np
from joblib import Parallel, delayed

from issrl import ISSAgent
from issrl.experiments.compare_report import trials_to_success
from issrl.learner.named import named_learner

env_id, overrides, episodes = sys.argv[1], json.loads(sys.argv[2]), int(sys.argv[3])
seeds = [int(x) for x in sys.argv[4:]]


def one(seed):
    env = gym.make(env_id)
    agent = ISSAgent(env.observation_space, env.action_space, seed=seed, config=named_learner("iss", overrides))
    log = agent.train(env, episodes)
    r = np.array(log.env_return)
    term = np.array(log.steps) < env.spec.max_episode_steps
    means = np.convolve(r, np.ones(20) / 20, mode="valid")
    reached = np.flatnonzero(means >= 195)
    splits = getattr(agent.states_, "splits", {})
    return (seed, float(r[-100:].mean()), trials_to_success(term.astype(float), 0.8),
            int(reached[0]) + 20 if len(reached) else None, agent.states_.n_states, splits)


out = [one(s) for s in seeds] if len(seeds) == 1 else Parallel(n_jobs=2)(delayed(one)(s) for s in seeds)
for seed, ret, t80, t195, n, splits in out:
    print(env_id, seed, f"return {ret:.1f} t80term {t80} to195 {t195} states {n} splits {splits}", flush=True)
print(env_id, "mean", round(float(np.mean([o[1] for o in out])), 1),
      "median t80", np.median([o[2] for o in out if o[2] is not None] or [np.nan]), flush=True)

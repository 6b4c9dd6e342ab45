"""Probe, not for main (F51): every tie fit of one run of `iss` beside its splits on a Gymnasium
task (state, the pair of primitives, the data, p, the lines' difference), the tie's variables from
the environment as for gym.py.

    python research/tie/fits.py TASK EPISODES SEED
"""
import sys

import gymnasium as gym
import numpy as np

import issrl.segmentation.segmentation as segmentation
from issrl import ISSAgent
from issrl.learner.named import named_learner

fit = segmentation.Segmentation._tie_fit


def printed(self, state, a, b):
    found = fit(self, state, a, b)
    shown = None if found is None else (f"p {found[0]:.2e}", np.round(found[1], 3), round(found[2], 3))
    print("fit", "state", state, "pair", a, b, "data", self.store.n, shown, flush=True)
    return found


segmentation.Segmentation._tie_fit = printed
env_id, episodes, seed = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
env = gym.make(env_id)
overrides = {"states": {"split_by": ["motion", "reward", "value", "tie"]}}
agent = ISSAgent(env.observation_space, env.action_space, seed=seed, config=named_learner("iss", overrides))
log = agent.train(env, episodes)
print(env_id, seed, "splits", agent.states_.splits, "return of the last 20", float(np.mean(log.env_return[-20:])))

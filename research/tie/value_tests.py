"""Probe, not for main (F52): every test of the value split in one run of `iss` on a Gymnasium
task: the halves' sizes, the spread of their returns (max - min), their mean and whether the
split is kept.

    python research/tie/value_tests.py TASK EPISODES SEED
"""
import sys

import gymnasium as gym
import numpy as np

import issrl.segmentation.segmentation as segmentation
from issrl import ISSAgent
from issrl.learner.named import named_learner

differ = segmentation.returns_differ


def printed(first, second, p):
    kept = differ(first, second, p)
    both = np.concatenate([first, second])
    print("value test", len(first), len(second), f"spread {np.ptp(both):.3g}", f"mean {both.mean():.6g}",
          "kept" if kept else "not kept", flush=True)
    return kept


segmentation.returns_differ = printed
env_id, episodes, seed = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
env = gym.make(env_id)
agent = ISSAgent(env.observation_space, env.action_space, seed=seed, config=named_learner("iss"))
log = agent.train(env, episodes)
print(env_id, seed, "splits", agent.states_.splits, "ended at the goal", [int(s < env.spec.max_episode_steps) for s in log.steps])

"""F42: 10 seeds of the default learner on a gym task: median trials to 80 % (20-trial window) and the mean return of the last 100 episodes.

Usage: OVER='{"values": {"rewards": {"scheme": "env", "gamma": 0.98}}}' python research/env_rewards_probe.py MountainCar-v0 500
"""
import sys, json, os, math, numpy as np, gymnasium as gym
from issrl import ISSAgent, named_learner
from issrl.learner.facts import TaskFacts
from issrl.experiments.compare_report import trials_to_success
env_id, trials = sys.argv[1], int(sys.argv[2])
over = json.loads(os.environ.get("OVER", "{}"))
seeds = range(int(os.environ.get("S0", 0)), int(os.environ.get("S0", 0)) + 10)
t80, ret = [], []
for seed in seeds:
    env = gym.make(env_id)
    a = ISSAgent(env.observation_space, env.action_space, seed=seed, config=named_learner("iss", over), task=TaskFacts())
    log = a.train(env, trials)
    t80.append(trials_to_success(np.array(log.success), 0.8)); ret.append(np.mean(log.env_return[-100:]))
print(env_id, os.environ.get("OVER", "{}"), "t80", t80, "median", np.median(t80), "ret100 %.1f" % np.mean(ret), flush=True)

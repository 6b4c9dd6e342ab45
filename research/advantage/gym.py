"""Probe, not for main: iss-action-cuts (persist off, the grid after AFTER episodes) on a gym task with
the time rewards given as JSON; ISS_ADV adds the advantage directions as candidate cuts. Prints the
last-100 return, episodes to 80 % terminated, episodes to a mean of 195 over 20, states.

    python research/advantage/gym.py TASK REWARDS_JSON AFTER SEEDS...
"""
import sys, json, numpy as np, gymnasium as gym
from joblib import Parallel, delayed
from issrl import ISSAgent
from issrl.learner.named import named_learner
from issrl.experiments.compare_report import trials_to_success

env_id, rewards, after = sys.argv[1], json.loads(sys.argv[2]), int(sys.argv[3])
seeds = [int(x) for x in sys.argv[4:]]

def one(seed):
    env = gym.make(env_id)
    cfg = named_learner("iss-action-cuts", {"states": {"after": after}, "actions": {"persist": False},
                        "values": {"rewards": {"scheme": "time", **rewards}}})
    agent = ISSAgent(env.observation_space, env.action_space, seed=seed, config=cfg)
    log = agent.train(env, 500)
    r = np.array(log.env_return)
    term = np.array(log.steps) < env.spec.max_episode_steps
    means = np.convolve(r, np.ones(20) / 20, mode="valid")
    reached = np.flatnonzero(means >= 195)
    return seed, float(r[-100:].mean()), trials_to_success(term.astype(float), 0.8), (int(reached[0]) + 20 if len(reached) else None), agent.states_.n_states

out = [one(s) for s in seeds] if len(seeds) == 1 else Parallel(n_jobs=2)(delayed(one)(s) for s in seeds)
for seed, ret, t80, t195, n in out:
    print(env_id, seed, f"return {ret:.1f} t80term {t80} to195 {t195} states {n}", flush=True)
print(env_id, "mean", round(float(np.mean([o[1] for o in out])), 1), flush=True)

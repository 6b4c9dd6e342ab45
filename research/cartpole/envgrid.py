"""Probe: the return grid under the environment's reward (ISS_ENVGRID=1), with ISS_OPTU=1 for optimism; after N episodes."""
import sys, numpy as np, gymnasium as gym
from issrl import ISSAgent
from issrl.learner.named import named_learner
env_id, after = sys.argv[1], int(sys.argv[2])
for seed in [int(x) for x in sys.argv[3:]]:
    env = gym.make(env_id)
    cfg = named_learner("iss-action-cuts", {"states": {"after": after}, "actions": {"persist": False},
                        "values": {"rewards": {"scheme": "env", "gamma": 0.99}}})
    agent = ISSAgent(env.observation_space, env.action_space, seed=seed, config=cfg)
    log = agent.train(env, 500)
    r = np.array(log.env_return)
    print(env_id, "after", after, seed, round(float(r[-100:].mean()), 1), agent.states_.n_states, flush=True)

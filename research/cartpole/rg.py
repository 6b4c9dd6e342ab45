"""Probe: the return grid on CartPole (time rewards: failure -1, no step cost), with or without relation candidates (ISS_REL)."""
import sys, numpy as np, gymnasium as gym
from issrl import ISSAgent
from issrl.learner.named import named_learner
after = int(sys.argv[1])
for seed in [int(x) for x in sys.argv[2:]]:
    env = gym.make("CartPole-v1")
    cfg = named_learner("iss-action-cuts", {"states": {"after": after}, "actions": {"persist": False},
                        "values": {"rewards": {"scheme": "time", "gamma": 0.99, "goal": 0.0, "failure": -1.0, "step_cost": 0.0}}})
    agent = ISSAgent(env.observation_space, env.action_space, seed=seed, config=cfg)
    log = agent.train(env, 500)
    r = np.array(log.env_return)
    means = np.convolve(r, np.ones(20) / 20, mode="valid")
    reached = np.flatnonzero(means >= 195)
    to195 = int(reached[0]) + 20 if len(reached) else None
    print("after", after, seed, round(float(r[-100:].mean()), 1), agent.states_.n_states, "to195", to195, flush=True)

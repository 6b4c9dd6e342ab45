"""Probe, not for main (F54): how the default's CartPole episodes end over the last 100 of 500 (the pole's angle, the cart's position, the time limit), per seed, with the tie directions.

    python research/tiedefault/ends.py SEEDS...
"""
import sys, gymnasium as gym, numpy as np
from issrl import ISSAgent

class Ends(gym.Wrapper):
    def __init__(self, env):
        super().__init__(env); self.ends = []
    def step(self, a):
        obs, r, term, trunc, info = self.env.step(a)
        if term:
            self.ends.append("x" if abs(obs[0]) > 2.4 else "angle")
        elif trunc:
            self.ends.append("limit")
        return obs, r, term, trunc, info

for seed in [int(s) for s in sys.argv[1:]]:
    env = Ends(gym.make("CartPole-v1"))
    agent = ISSAgent(env.observation_space, env.action_space, seed=seed)
    log = agent.train(env, 500)
    last = env.ends[-100:]
    print(seed, {k: last.count(k) for k in ("x", "angle", "limit")}, round(float(np.mean(log.env_return[-100:])), 1),
          agent.n_states, agent.states_.splits,
          np.round(agent.states_.segmentation.tie_directions(), 2).tolist(), flush=True)

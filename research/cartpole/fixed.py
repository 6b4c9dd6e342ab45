"""Diagnostic: iss's values and actions over a fixed CartPole grid (signs of angle and angular velocity, and finer)."""
import sys, numpy as np, gymnasium as gym
from dataclasses import replace
from issrl import ISSAgent
from issrl.learner.named import named_learner
from issrl.learner.states import FixedGridConfig

class Signs:
    def __init__(self, cuts):  # cuts: per feature list
        self.cuts = cuts
        self.n_states = int(np.prod([len(c) + 1 for c in cuts]))
    def state(self, s):
        i = 0
        for k, c in enumerate(self.cuts):
            i = i * (len(c) + 1) + int(np.searchsorted(c, s[k]))
        return i

class Relation:
    n_states = 2
    def state(self, s):
        return int(s[2] + 0.5 * s[3] > 0)

grids = {
    "signs": [[], [], [0.0], [0.0]],
    "fine": [[], [-0.5, 0.5], [-0.05, 0.0, 0.05], [-0.5, 0.0, 0.5]],
}
name, cap = sys.argv[1], int(sys.argv[2])
for seed in [int(x) for x in sys.argv[3:]]:
    env = gym.make("CartPole-v1")
    base = named_learner("iss", {"actions": {"max_macro_steps": cap, "epsilon": float(__import__("os").environ.get("EPS", "0"))}})
    cfg = replace(base, states=FixedGridConfig(Relation() if name == "relation" else Signs(grids[name])))
    agent = ISSAgent(env.observation_space, env.action_space, seed=seed, config=cfg)
    log = agent.train(env, 500)
    r = np.array(log.env_return)
    print(name, cap, seed, round(float(r[-100:].mean()), 1), round(float(r.max()), 1), flush=True)
    print(np.round(agent.values_.q, 2), agent.values_.uses)
    R = []
    for ep in range(10):
        o, _ = env.reset(seed=1000 + ep); done = False; tot = 0
        while not done:
            a, _ = agent.predict(o, deterministic=True)
            o, rew, term, trunc, _ = env.step(int(a)); tot += rew; done = term or trunc
        R.append(tot)
    print("greedy", np.mean(R), "policy", [int(np.argmax(agent.values_.q[i])) for i in range(len(agent.values_.q))])

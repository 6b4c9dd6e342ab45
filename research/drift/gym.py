"""Probe, not for main: the default on a Gymnasium task over seeds, with the variables in the
environment; per seed the mean return of the last 100 episodes, the greedy return over 20 reset
seeds 1000-1019, states, splits and tie directions.

    python research/drift/gym.py TASK EPISODES SEEDS...
"""
import sys, gymnasium as gym, numpy as np
from joblib import Parallel, delayed
from issrl import ISSAgent


def run(task, seed, episodes):
    env = gym.make(task)
    agent = ISSAgent(env.observation_space, env.action_space, seed=seed)
    log = agent.train(env, episodes)
    ev = gym.make(task)
    rets = []
    for k in range(20):
        obs, _ = ev.reset(seed=1000 + k)
        done, total, macro = False, 0.0, None
        while not done:
            a, macro = agent.predict(obs, state=macro, deterministic=True)
            obs, r, te, tr, _ = ev.step(int(a))
            total += r
            done = te or tr
        rets.append(total)
    to195 = next((i + 1 for i in range(19, len(log.env_return)) if np.mean(log.env_return[i - 19:i + 1]) >= 195), None)
    return (seed, round(float(np.mean(log.env_return[-100:])), 1), round(float(np.mean(rets)), 1), to195,
            agent.n_states, agent.states_.splits, np.round(agent.states_.segmentation.tie_directions(), 2).tolist())


task, episodes = sys.argv[1], int(sys.argv[2])
rows = Parallel(n_jobs=2)(delayed(run)(task, int(s), episodes) for s in sys.argv[3:])
for row in rows:
    print(*row, flush=True)
print("mean last-100", round(float(np.mean([r[1] for r in rows])), 1), "greedy", round(float(np.mean([r[2] for r in rows])), 1))

import sys, os, numpy as np, gymnasium as gym
from issrl import ISSAgent
from issrl.learner.named import named_learner
q0 = float(sys.argv[1]); env_id = sys.argv[2]
for seed in [int(x) for x in sys.argv[3:]]:
    env = gym.make(env_id)
    cfg = named_learner("iss", {"values": {"initial_q": q0}})
    agent = ISSAgent(env.observation_space, env.action_space, seed=seed, config=cfg)
    log = agent.train(env, 500)
    r = np.array(log.env_return)
    print(env_id, q0, seed, round(float(r[-100:].mean()), 1), agent.states_.n_states, flush=True)

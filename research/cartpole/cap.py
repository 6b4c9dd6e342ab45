import sys, numpy as np, gymnasium as gym
from issrl import ISSAgent
from issrl.learner.named import named_learner
cap = int(sys.argv[1]); seeds = [int(x) for x in sys.argv[2:]]
for seed in seeds:
    env = gym.make("CartPole-v1")
    cfg = named_learner("iss", {"actions": {"max_macro_steps": cap}})
    agent = ISSAgent(env.observation_space, env.action_space, seed=seed, config=cfg)
    log = agent.train(env, 500)
    r = np.array(log.env_return)
    print(cap, seed, round(float(r[-100:].mean()), 1), agent.n_states if hasattr(agent, "n_states") else "", flush=True)

"""Probe: the return grid on a gym task, time rewards given as JSON, after N trials; prints last-100 return and episodes to 80 % terminated."""
import sys, json, numpy as np, gymnasium as gym
from issrl import ISSAgent
from issrl.learner.named import named_learner
from issrl.experiments.compare_report import trials_to_success
env_id, after, rewards = sys.argv[1], int(sys.argv[2]), json.loads(sys.argv[3])
for seed in [int(x) for x in sys.argv[4:]]:
    env = gym.make(env_id)
    cfg = named_learner("iss-action-cuts", {"states": {"after": after}, "actions": {"persist": False},
                        "values": {"rewards": {"scheme": "time", **rewards}}})
    agent = ISSAgent(env.observation_space, env.action_space, seed=seed, config=cfg)
    log = agent.train(env, 500)
    r = np.array(log.env_return)
    term = np.array(log.steps) < env.spec.max_episode_steps
    print(env_id, "after", after, seed, round(float(r[-100:].mean()), 1), trials_to_success(term.astype(float), 0.8), agent.states_.n_states, flush=True)

import numpy as np, gymnasium as gym
env = gym.make("CartPole-v1"); R=[]
for ep in range(20):
    o,_ = env.reset(seed=ep); done=False; r=0
    while not done:
        o,rew,term,trunc,_ = env.step(int(o[3] > 0)); r+=rew; done=term or trunc
    R.append(r)
print("bang-bang on ang vel", np.mean(R))
R=[]
for ep in range(20):
    o,_ = env.reset(seed=ep); done=False; r=0
    while not done:
        o,rew,term,trunc,_ = env.step(int(o[2] + 0.5*o[3] > 0)); r+=rew; done=term or trunc
    R.append(r)
print("angle+0.5 angvel", np.mean(R))

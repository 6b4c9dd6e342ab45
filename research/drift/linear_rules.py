"""Probe, not for main: fixed linear rules on CartPole-v1, the cart position weight against its velocity weight
(angle 1, angular velocity 0.25, raw units), reset seeds 1000-1019.

    python research/drift/linear_rules.py
"""
import gymnasium as gym, numpy as np
env = gym.make("CartPole-v1")
def ret(w, c=0.0, n=20):
    out=[]
    for k in range(n):
        o,_=env.reset(seed=1000+k); t=0; done=False
        while not done:
            o,r,te,tr,_=env.step(int(o@w + c > 0)); t+=r; done=te or tr
        out.append(t)
    return np.mean(out)
print("xw \\ vw", [-0.1,0,0.1,0.3,0.7])
for xw in [0,0.1,0.3,0.5,0.7]:
    print(xw, [ret(np.array([xw, vw, 1.0, 0.25])) for vw in [-0.1,0,0.1,0.3,0.7]])

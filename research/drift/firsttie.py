"""Probe, not for main: the first tie's record on CartPole, refitted by several rules, each fit's
rule "push left where d . x_scaled + c > 0" played on its own over reset seeds 1000-1019.

    python research/drift/firsttie.py SEEDS...
"""
import os, sys, gymnasium as gym, numpy as np
from issrl import ISSAgent
from issrl.segmentation.tie import fit_tie


def play(rule, n=20):
    env = gym.make("CartPole-v1")
    out = []
    for k in range(n):
        obs, _ = env.reset(seed=1000 + k)
        done, total = False, 0.0
        while not done:
            obs, r, te, tr, _ = env.step(int(rule(obs)))
            total += r
            done = te or tr
        out.append(total)
    return float(np.mean(out))


def greedy(agent, n=20):
    env = gym.make("CartPole-v1")
    out = []
    for k in range(n):
        obs, _ = env.reset(seed=1000 + k)
        done, total, macro = False, 0.0, None
        while not done:
            a, macro = agent.predict(obs, state=macro, deterministic=True)
            obs, r, te, tr, _ = env.step(int(a))
            total += r
            done = te or tr
        out.append(total)
    return float(np.mean(out))


def variants(sides):
    rows = {}
    for name, env_value in (("ols", None), ("refit.01", "0.01")):
        if env_value is None:
            os.environ.pop("ISS_TIE_REFIT", None)
        else:
            os.environ["ISS_TIE_REFIT"] = env_value
        rows[name] = fit_tie(*sides)
    os.environ.pop("ISS_TIE_REFIT", None)
    for keep in ():
        rows[f"only{keep}"] = subset_tie(sides, keep)
    rows["sq"] = quad_tie(sides, False)


    return rows


def quad_tie(sides, cross, cubes=False, power=0.5):
    """Each primitive's returns on the features and their squares (and products), centred at the
    pooled data's mean; the tie the difference's linear part there."""
    centre = np.concatenate([x for x, _, _ in sides]).mean(axis=0)
    dim = len(centre)
    coefs = []
    for x, y, visits in sides:
        z = x - centre
        extra = [z[:, i] * z[:, j] for i in range(dim) for j in range(i, dim) if cross or i == j]
        w = np.asarray(visits, dtype=float) ** power
        if cubes:
            extra += [z[:, i] ** 3 for i in range(dim)]
        design = np.column_stack([z, np.column_stack(extra), np.ones(len(y))])
        c, *_ = np.linalg.lstsq(design * w[:, None], y * w, rcond=None)
        coefs.append(c)
    diff = coefs[0] - coefs[1]
    class T: pass
    t = T(); t.direction = diff[:dim]; t.offset = float(diff[-1] - diff[:dim] @ centre)
    return t


def subset_tie(sides, keep):
    coefs = []
    for x, y, visits in sides:
        w = np.sqrt(visits)
        design = np.column_stack([x[:, keep], np.ones(len(y))])
        c, *_ = np.linalg.lstsq(design * w[:, None], y * w, rcond=None)
        coefs.append(c)
    diff = coefs[0] - coefs[1]
    d = np.zeros(sides[0][0].shape[1])
    d[keep] = diff[:-1]
    class T: pass
    t = T(); t.direction = d; t.offset = float(diff[-1])
    return t


for seed in map(int, sys.argv[1:]):
    env = gym.make("CartPole-v1")
    agent = ISSAgent(env.observation_space, env.action_space, seed=seed)
    log = agent.train(env, 500, callback=lambda trial, row: agent.n_states < 2)
    seg = agent.states_.segmentation
    store = seg.store
    n = store.n
    has = store.step_return_count[:n] > 0
    sides = []
    for m in (0, 1):
        rows = np.flatnonzero(has & (store.primitive[:n] == m))
        c = store.step_return_count[rows]
        sides.append((store.scaled(store.s[rows]), store.step_return_sum[rows] / c, c))
    weights = store.weights.copy()
    out = [f"seed {seed} tie after {len(log.env_return)} ep, data {len(sides[0][1])}+{len(sides[1][1])}",
           f"greedy {greedy(agent):.1f}"]
    for name, tie in variants(sides).items():
        if tie is None:
            out.append(f"{name}: none")
            continue
        d, c = tie.direction, tie.offset
        ret = play(lambda o: 0 if (o * weights) @ d + c > 0 else 1)
        unit = -d / np.linalg.norm(d)
        out.append(f"{name}: {ret:.1f} push-right dir {np.round(unit, 2).tolist()} raw {np.round(-d * weights / abs(d[2] * weights[2]), 2).tolist()}")
    print(" | ".join(out), flush=True)

"""Probe, not for main: fits of the first tie on /tmp/rec records (research/drift/collect.py), each
fit's rule played alone over reset seeds 1000-1019; means by seed set and a Wilcoxon test against
the plain fit.

    python research/drift/evalfit.py ols manly exp10 bwd0.01 ...
"""
import sys, glob, gymnasium as gym, numpy as np
from joblib import Parallel, delayed

def play(d, c, weights, n=20):
    env = gym.make("CartPole-v1"); out = []
    for k in range(n):
        obs, _ = env.reset(seed=1000 + k); done, total = False, 0.0
        while not done:
            obs, r, te, tr, _ = env.step(0 if (obs * weights) @ d + c > 0 else 1); total += r; done = te or tr
        out.append(total)
    return float(np.mean(out))

def lines(sides, transform=None, keep=None, squares=False, kernel=None):
    dim = sides[0][0].shape[1]; keep = list(range(dim)) if keep is None else keep
    centre = np.concatenate([x for x, _, _ in sides]).mean(axis=0)
    coefs = []
    for x, y, n in sides:
        z = (x - centre)[:, keep]
        y = transform(y) if transform else y
        w = np.sqrt(n.astype(float))
        if kernel is not None:
            r2 = np.sum((x - centre) ** 2, axis=1); w = w * np.exp(-r2 / (2 * kernel ** 2 * np.mean(r2)))
        cols = [z] + ([z ** 2] if squares else []) + [np.ones((len(y), 1))]
        D = np.column_stack(cols)
        c, *_ = np.linalg.lstsq(D * w[:, None], y * w, rcond=None); coefs.append(c)
    diff = coefs[0] - coefs[1]
    d = np.zeros(dim); d[keep] = diff[:len(keep)]
    return d, float(diff[-1] - d @ centre)

RULES = {
    **{f"exp{k}": {"transform": (lambda k: lambda y: -np.exp(-y / k))(k)} for k in (3, 5, 7, 10, 15, 20, 30, 60)},
    "ols": {},
    "sq": {"squares": True},
    "log1p": {"transform": np.log1p},
    "expneg": {"transform": lambda y: -np.exp(-y / np.median(y))},
    "exp10": {"transform": lambda y: -np.exp(-y / 10.0)},
    "kernel1": {"kernel": 1.0},
    "kernel0.5": {"kernel": 0.5},
    "drop-x(oracle)": {"keep": [1, 2, 3]},
    "pole(oracle)": {"keep": [2, 3]},
}

def manly(sides, replicate):
    """lambda of Manly's exponential transform (e^{lam y} - 1) / lam by the profile likelihood of the two lines."""
    best, best_ll = 0.0, -np.inf
    ys = np.concatenate([y for _, y, _ in sides]); ns = np.concatenate([n for _, _, n in sides]).astype(float)
    for lam in [0.0] + [-1.0 / s for s in np.geomspace(1, 1000, 61)]:
        g = (lambda y: (np.exp(lam * y) - 1) / lam) if lam else (lambda y: y)
        rss = 0.0
        for x, y, n in sides:
            D = np.column_stack([x, np.ones(len(y))]); w = np.sqrt(n.astype(float))
            c, *_ = np.linalg.lstsq(D * w[:, None], g(y) * w, rcond=None)
            rss += float(np.sum(((D @ c - g(y)) * w) ** 2))
        if replicate:
            N = ns.sum(); ll = -N / 2 * np.log(rss / N) + lam * float(ns @ ys)
        else:
            N = len(ys); ll = -N / 2 * np.log(rss / ns.sum()) + lam * float(ys.sum())
        if ll > best_ll:
            best, best_ll = lam, ll
    return best

def backward(sides, g, level):
    """Backward elimination on the transformed returns: drop the feature whose slopes' difference
    is least significant until every kept one is at `level`."""
    from scipy import stats
    dim = sides[0][0].shape[1]; keep = list(range(dim))
    while keep:
        k = len(keep); coefs, var, rss = [], np.zeros(k + 1), 0.0
        for x, y, n in sides:
            w = np.sqrt(n.astype(float)); D = np.column_stack([x[:, keep], np.ones(len(y))]) * w[:, None]
            c, *_ = np.linalg.lstsq(D, g(y) * w, rcond=None)
            rss += float(np.sum((D @ c - g(y) * w) ** 2)); var += np.diag(np.linalg.pinv(D.T @ D)); coefs.append(c)
        dof = sum(len(y) for _, y, _ in sides) - 2 * (k + 1)
        diff = coefs[0] - coefs[1]
        pk = 2 * stats.t.sf(np.abs(diff[:k] / np.sqrt(rss / dof * var[:k])), dof)
        worst = int(np.argmax(pk))
        if pk[worst] <= level:
            break
        keep.pop(worst)
    d = np.zeros(dim); d[keep] = diff[:len(keep)]
    return d, float(diff[-1]), keep

def one(path, names):
    r = np.load(path); sides = [(r["x0"], r["y0"], r["n0"]), (r["x1"], r["y1"], r["n1"])]
    out = []
    for k in names:
        if k.startswith("bwd"):
            lam = manly(sides, False); ys = np.concatenate([r["y0"], r["y1"]]); m = ys.mean()
            g = (lambda y: np.expm1(lam * (y - m)) / lam) if lam else (lambda y: y)
            d, c, keep = backward(sides, g, float(k[3:]))
            out.append(play(d, c, r["weights"]))
            print(path, k, keep, out[-1], file=sys.stderr)
        elif k.startswith("manly"):
            lam = manly(sides, k == "manly-rep")
            g = (lambda y: (np.exp(lam * y) - 1) / lam) if lam else None
            out.append(play(*lines(sides, transform=g), r["weights"]))
            print(path, k, "s", round(-1 / lam, 1) if lam else "inf", "mean y", round(float(np.concatenate([r["y0"], r["y1"]]).mean()), 1), out[-1], file=sys.stderr)
        else:
            out.append(play(*lines(sides, **RULES[k]), r["weights"]))
    return int(path.split("/")[-1][:-4]), out

names = sys.argv[1:] or list(RULES)
paths = sorted(glob.glob("/tmp/rec/*.npz"), key=lambda p: int(p.split("/")[-1][:-4]))
res = dict(Parallel(n_jobs=int(__import__('os').environ.get('JOBS', 2)))(delayed(one)(p, names) for p in paths))
a = np.array([res[s] for s in sorted(res)])
from scipy.stats import wilcoxon
for j, k in enumerate(names):
    s = f"{k:15s} 0-9 {a[:10, j].mean():6.1f}  10-39 {a[10:40, j].mean():6.1f}  40-59 {a[40:, j].mean():6.1f}  all {a[:, j].mean():6.1f} at500 {np.sum(a[:, j] >= 499)}"
    if j: s += f"  p vs ols {wilcoxon(a[:, j], a[:, 0]).pvalue:.3f}"
    print(s, flush=True)
np.save("/tmp/evalfit_last.npy", a)

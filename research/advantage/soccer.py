"""Probe, not for main: the soccer default on soccer seeds; prints last-200 success (and at trials
100-300, 550-750) and states. ISS_ADV switches the advantage directions on.

    python research/advantage/soccer.py TAG START TRIALS SEEDS...
"""
import sys, numpy as np
from joblib import Parallel, delayed
from issrl.experiments.config import ShootConfig
from issrl.experiments.runner import run_shoot

tag, start, trials = sys.argv[1], sys.argv[2], int(sys.argv[3])
seeds = [int(x) for x in sys.argv[4:]]

def one(seed):
    cfg = ShootConfig().with_overrides({"start": start, "trials": trials})
    rows = run_shoot(cfg, seed, f"/tmp/adv/{tag}", resume=True).metrics
    s = np.array([r["success"] for r in rows], dtype=float)
    return seed, s[-200:].mean(), s[100:300].mean(), s[550:750].mean(), rows[-1]["states"]

out = [one(s) for s in seeds] if len(seeds) == 1 else Parallel(n_jobs=2)(delayed(one)(s) for s in seeds)
for seed, last, at300, at750, states in out:
    print(tag, seed, f"last200 {100*last:.1f} at300 {100*at300:.1f} at750 {100*at750:.1f} states {states}", flush=True)
print(tag, "mean", round(100 * float(np.mean([o[1] for o in out])), 1), flush=True)

"""Probe, not for main: a learner on soccer seeds; prints last-200 success (and at 300, 750) and states.

    python research/tree/soccer.py TAG START TRIALS SEEDS...   (ISS_* variables switch the probe)
"""
import sys, numpy as np
from joblib import Parallel, delayed
from issrl.experiments.config import ShootConfig
from issrl.experiments.runner import run_shoot

tag, start, trials = sys.argv[1], sys.argv[2], int(sys.argv[3])
seeds = [int(x) for x in sys.argv[4:]]
learner = "iss-action-cuts"

def _hand_values():  # ISS_TREE_TARGET=td: the tree reads the learner's values
    from issrl.learner.agent import ISSAgent
    if getattr(ISSAgent, "_tree_patched", False):
        return
    original = ISSAgent._initialise
    def initialise(self):
        original(self)
        if hasattr(self.states_, "q_source"):
            self.states_.q_source = self.values_
    ISSAgent._initialise, ISSAgent._tree_patched = initialise, True

def one(seed):
    _hand_values()
    cfg = ShootConfig().with_overrides({"start": start, "trials": trials})
    rows = run_shoot(cfg, seed, f"/tmp/tree/{tag}", resume=True).metrics
    s = np.array([r["success"] for r in rows], dtype=float)
    return seed, s[-200:].mean(), s[100:300].mean(), s[550:750].mean(), rows[-1]["states"]

out = [one(s) for s in seeds] if len(seeds) == 1 else Parallel(n_jobs=2)(delayed(one)(s) for s in seeds)
for seed, last, at300, at750, states in out:
    print(tag, seed, f"last200 {100*last:.1f} at300 {100*at300:.1f} at750 {100*at750:.1f} states {states}", flush=True)
print(tag, "mean", round(100 * float(np.mean([o[1] for o in out])), 1), flush=True)

"""Fingerprints of short seeded runs, to show that a restructuring leaves behaviour unchanged.

`tests/data/behaviour.json` holds the per-trial success, steps, return and states of short runs
of the kept named learners and of the tabular baselines, as `issrl compare` builds them (the two
grid learners past their build at trial 300), and of an `issrl shoot` run with Fig. 6's ball
change. `test_behaviour_unchanged.py` replays them. To record them anew, on purpose, after a
change that is meant to alter behaviour: `python -m tests.behaviour` (and say so in the commit).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

GOLDEN = Path(__file__).parent / "data" / "behaviour.json"

COMPARE_RUNS = (
    ("soccer-easy", "grid319", 1, 40),
    ("soccer-easy", "tilecoding", 1, 40),
    ("soccer-paper", "grid319", 0, 20),
    ("soccer-paper", "tilecoding", 0, 20),
    ("MountainCar-v0", "iss", 0, 15),
    ("Acrobot-v1", "iss", 0, 8),
    ("soccer-easy", "iss-faithful", 1, 40),
    ("soccer-paper", "iss-faithful", 0, 20),
    ("soccer-easy", "iss-persist-time", 1, 40),
    ("soccer-real-easy", "iss-persist-time", 0, 12),
    ("soccer-easy", "iss-action-cuts", 1, 310),
    ("soccer-paper", "iss-action-cuts", 0, 310),
)
"""(task, agent, seed, trials) of the replayed comparison runs."""


def compare_fingerprint(task_name: str, agent: str, seed: int, trials: int) -> dict[str, list[Any]]:
    """The training log of one comparison run, as `issrl compare` builds and trains it."""
    from issrl.experiments.contenders import TASKS, build_learner

    task = TASKS[task_name]
    env = task.make_env()
    log = build_learner(agent, task, env, seed).train(env, trials)
    env.close()
    return {"success": list(log.success), "steps": list(log.steps), "env_return": list(log.env_return),
            "n_states": list(log.n_states)}


def shoot_fingerprint(out_dir: Path) -> dict[str, list[Any]]:
    """Per-trial metrics of a short `issrl shoot` run with Fig. 6's ball change."""
    from issrl.experiments.config import ShootConfig
    from issrl.experiments.runner import run_shoot

    config = ShootConfig(learner="iss-faithful", trials=16, ball_change_trial=10, checkpoint_every=5, snapshot_trials=())
    rows = run_shoot(config, 3, out_dir).metrics
    return {name: [row[name] for row in rows] for name in ("success", "steps", "return", "states", "data")}


def record(tmp: Path) -> dict[str, Any]:
    runs = {f"{task}/{agent}/seed{seed}/{trials}": compare_fingerprint(task, agent, seed, trials)
            for task, agent, seed, trials in COMPARE_RUNS}
    runs["shoot"] = shoot_fingerprint(tmp)
    return runs


if __name__ == "__main__":
    import tempfile

    with tempfile.TemporaryDirectory() as folder:
        GOLDEN.write_text(json.dumps(record(Path(folder)), indent=1) + "\n", encoding="utf-8")
    print(f"wrote {GOLDEN}")

"""Fingerprints of short seeded runs, to show that a restructuring leaves behaviour unchanged.

`tests/data/behaviour.json` holds the per-trial success, steps, return and states of short runs
of each agent of `issrl compare` (as it builds them) and of `issrl shoot` with a curriculum and
Fig. 6's ball change, recorded before the learner was restructured (issue 12), and of the
learner issue's configurations (`iss`, `iss-planned`, `iss-action`, and on the soccer task
`iss-motion-b`) when they were added; the
MountainCar `iss` run was recorded anew when the defaults took the value split and backward
replay, and the run recorded before is `iss-ab`'s, the same settings under their new name; and
anew when the motion split took policy A's place, the run before being `iss-prediction`'s, and
again when the defaults kept policy A beside the motion split, the run before being `iss-motion`'s;
and again when the motion split pooled its reversals over the primitives, added stops and took
policy A's place in the defaults (`iss-motion`'s run of the rule before was dropped with it; the
defaults of before, under the new rule, are `iss-prediction-motion`'s); and again, both of
those, when the motion split's cuts came to bind new places (`Segmentation.classify`).
The test `test_behaviour_unchanged.py` replays them. To record them anew, on purpose, after a change that
is meant to alter behaviour: `python -m tests.behaviour` (and say so in the commit).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

GOLDEN = Path(__file__).parent / "data" / "behaviour.json"

COMPARE_RUNS = (
    ("soccer-easy", "iss-paper", 1, 40),
    ("soccer-easy", "iss-primitive", 2, 40),
    ("soccer-easy", "grid319", 1, 40),
    ("soccer-easy", "tilecoding", 1, 40),
    ("soccer-paper", "iss-paper", 0, 20),
    ("soccer-paper", "grid319", 0, 20),
    ("soccer-paper", "tilecoding", 0, 20),
    ("MountainCar-v0", "iss", 0, 15),
    ("MountainCar-v0", "iss-prediction", 0, 15),
    ("MountainCar-v0", "iss-prediction-motion", 0, 15),
    ("MountainCar-v0", "iss-ab", 0, 15),
    ("soccer-easy", "iss", 1, 40),
    ("soccer-paper", "iss", 0, 20),
    ("soccer-easy", "iss-planned", 1, 30),
    ("soccer-easy", "iss-action", 1, 30),
    ("soccer-easy", "iss-motion-b", 1, 30),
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
    """Per-trial metrics of a short `issrl shoot` run with a curriculum and the ball change."""
    from issrl.experiments.config import ShootConfig
    from issrl.experiments.runner import run_shoot

    config = ShootConfig(learner="iss-paper", trials=16, curriculum_trials=8, ball_change_trial=10, checkpoint_every=5,
                         snapshot_trials=())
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

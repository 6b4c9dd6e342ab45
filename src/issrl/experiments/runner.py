"""The experiment loop: one learner on the soccer task for one seed, with its run folder on disk.

A run folder `runs/{task}__{agent}__seed{n}/` holds `config.toml` (everything needed to rerun it),
`metrics.csv` (one row a trial), `model/` (the final learner), `model-trial{k}/` snapshots,
`curves.png`, and `checkpoints/`. A checkpoint is a complete folder `checkpoints/trial-{k}/` (the
learner and the metrics so far); `checkpoints/latest.json`, replaced atomically once the folder is
complete, names the newest one, so a crash at any moment leaves a loadable checkpoint behind and
`resume=True` continues to the same result as a run that was never interrupted.
"""

from __future__ import annotations

import csv
import io
import shutil
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym

from issrl import interrupts
from issrl.learner import ISSAgent
from issrl.experiments.config import ShootConfig, differences, load_config, save_config
from issrl.experiments.curves import plot_run_curves
from issrl.persistence import atomic_write_bytes, read_json, write_json

__all__ = ["METRIC_COLUMNS", "RunResult", "read_metrics", "run_shoot"]

METRIC_COLUMNS = ("trial", "success", "steps", "return", "states", "data", "wall_time_s")
"""Columns of metrics.csv, one row a trial."""

_KEPT_CHECKPOINTS = 2

REUSED = "finished: reused, not run again (remove it, or choose another folder, to run it anew)"
"""The note of a run found finished on disk."""


@dataclass
class RunResult:
    """A finished (or resumed and finished) run."""

    run_dir: Path
    metrics: list[dict[str, Any]]
    agent: ISSAgent
    reused: bool = False
    """Whether the run was found finished on disk and not run again."""


def metrics_csv(rows: list[dict[str, Any]]) -> bytes:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=METRIC_COLUMNS, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return buffer.getvalue().encode("utf-8")


def read_metrics(path: str | Path) -> list[dict[str, Any]]:
    """Rows of a metrics.csv with typed values; a malformed file raises naming it."""
    try:
        with open(path, newline="", encoding="utf-8") as handle:
            reader = csv.DictReader(handle)
            if tuple(reader.fieldnames or ()) != METRIC_COLUMNS:
                raise ValueError(f"columns {reader.fieldnames} are not {list(METRIC_COLUMNS)}")
            return [
                {
                    "trial": int(row["trial"]),
                    "success": row["success"] == "True",
                    "steps": int(row["steps"]),
                    "return": float(row["return"]),
                    "states": int(row["states"]),
                    "data": int(row["data"]),
                    "wall_time_s": float(row["wall_time_s"]),
                }
                for row in reader
            ]
    except FileNotFoundError:
        raise FileNotFoundError(f"{path} does not exist") from None
    except (ValueError, KeyError, TypeError) as exc:
        raise ValueError(f"{path} is not a valid metrics file: {exc}") from None


def _save_checkpoint(run_dir: Path, agent: ISSAgent, rows: list[dict[str, Any]]) -> None:
    folder = run_dir / "checkpoints" / f"trial-{len(rows):06d}"
    if folder.exists():
        shutil.rmtree(folder)
    try:
        agent.save(folder)
        atomic_write_bytes(folder / "metrics.csv", metrics_csv(rows))
    except BaseException:
        # A folder cut short (a full disk, an interrupt) is no checkpoint: the latest stays the last whole one.
        shutil.rmtree(folder, ignore_errors=True)
        raise
    write_json(run_dir / "checkpoints" / "latest.json", {"trials": len(rows), "folder": folder.name})
    older = sorted(p for p in (run_dir / "checkpoints").glob("trial-*") if p.is_dir())[:-_KEPT_CHECKPOINTS]
    for stale in older:
        shutil.rmtree(stale)


def _checkpoint_in(folder: Path, trials: int | None) -> tuple[ISSAgent, list[dict[str, Any]]]:
    """The learner and metrics of one checkpoint folder, checked to fit together (and to hold
    `trials` trials, where the pointer names them); a damaged one raises naming what is wrong."""
    agent = ISSAgent.load(folder)
    rows = read_metrics(folder / "metrics.csv")
    if len(rows) != agent.trials_done_ or (trials is not None and len(rows) != trials):
        raise ValueError(f"checkpoint {folder} is inconsistent: {len(rows)} metric rows for {agent.trials_done_} trials")
    return agent, rows


def _load_checkpoint(run_dir: Path) -> tuple[ISSAgent, list[dict[str, Any]], str] | None:
    """The newest whole checkpoint of a run (None: the run has none yet) and a note on any newer
    one found damaged, which is passed over; if none is whole, a ValueError says what to remove."""
    checkpoints = run_dir / "checkpoints"
    pointer = checkpoints / "latest.json"
    if not pointer.exists():
        return None
    damaged: list[str] = []
    named: tuple[Path, int | None] | None = None
    try:
        latest = read_json(pointer)
        if not isinstance(latest, dict) or not isinstance(latest.get("folder"), str) or "/" in latest["folder"]:
            raise ValueError(f"{pointer} is not a valid checkpoint pointer")
        named = (checkpoints / latest["folder"], latest.get("trials"))
    except ValueError as exc:
        damaged.append(str(exc))
    candidates = [] if named is None else [named]
    candidates += [(folder, None) for folder in sorted(checkpoints.glob("trial-*"), reverse=True)
                   if folder.is_dir() and (named is None or folder != named[0])]
    for folder, trials in candidates:
        try:
            agent, rows = _checkpoint_in(folder, trials)
        except (ValueError, FileNotFoundError) as exc:
            damaged.append(str(exc))
            continue
        note = f"passed over a damaged checkpoint ({'; '.join(damaged)})" if damaged else ""
        return agent, rows, note
    raise ValueError(f"{run_dir} has no whole checkpoint to resume from ({'; '.join(damaged)}); remove {run_dir} "
                     "to run it again from the start")


def run_shoot(
    config: ShootConfig,
    seed: int,
    out_dir: str | Path = "runs",
    resume: bool = False,
    on_trial: Callable[[dict[str, Any]], None] | None = None,
    on_start: Callable[[Path, int, str], None] | None = None,
) -> RunResult:
    """Run (or resume, or reuse) one seed of the shooting experiment.

    Args:
        config: the experiment.
        seed: the learner's seed (each trial's start is derived from it).
        out_dir: parent of the run folder.
        resume: continue an interrupted run from its latest checkpoint. Without it an existing
            finished run is reused as it is, and an unfinished one is an error.
        on_trial: called with each new metrics row (for progress bars).
        on_start: called with the run folder, the trials already done (0 for a new run, the
            checkpoint's for a resumed one, all of them for a finished run) and a note: "", what
            was passed over (a damaged checkpoint), or `REUSED` for a finished run.

    Within `issrl.interrupts.deferred_interrupts()`, a SIGINT or SIGTERM stops the run after the
    trial in progress: a checkpoint is written and `issrl.interrupts.Interrupted` raised.
    """
    # Everything is checked (the environment's and the learner's settings, the seed) before the
    # run folder is touched, so a bad setting leaves nothing behind to trip the next run.
    env = config.make_env()
    try:
        return _run_in(env, config, seed, Path(out_dir), resume, on_trial, on_start)
    finally:
        env.close()


def _run_in(
    env: gym.Env, config: ShootConfig, seed: int, out_dir: Path, resume: bool,
    on_trial: Callable[[dict[str, Any]], None] | None, on_start: Callable[[Path, int, str], None] | None,
) -> RunResult:
    agent = ISSAgent(env.observation_space, env.action_space, config=config.agent_config(), task=config.task_facts,
                     seed=seed)
    run_dir = out_dir / config.run_name(seed)
    saved_config = run_dir / "config.toml"
    rows: list[dict[str, Any]] = []
    note = ""
    if saved_config.exists():
        previous = load_config(saved_config).to_document()
        if previous != config.to_document():
            changed = "; ".join(differences(previous, config.to_document()))
            raise ValueError(f"{run_dir} holds a run with another configuration ({changed}); choose another folder or remove it")
        if (run_dir / "model" / "agent.json").exists() and (run_dir / "metrics.csv").exists():
            # Finished: reused as it is, with or without resume, and not written again.
            finished = RunResult(run_dir, read_metrics(run_dir / "metrics.csv"), ISSAgent.load(run_dir / "model"), reused=True)
            if on_start is not None:
                on_start(run_dir, len(finished.metrics), REUSED)
            return finished
        if not resume:
            raise FileExistsError(f"{run_dir} holds an unfinished run: pass resume=True (--resume) to continue it")
        checkpoint = _load_checkpoint(run_dir)
        if checkpoint is not None:
            agent, rows, note = checkpoint
    else:
        made = not run_dir.exists()
        try:
            run_dir.mkdir(parents=True, exist_ok=True)
            save_config(config, saved_config)
        except BaseException:
            if made:
                shutil.rmtree(run_dir, ignore_errors=True)  # nothing of a run that never began is left
            raise

    if on_start is not None:
        on_start(run_dir, len(rows), note)
    while len(rows) < config.trials:
        trial = len(rows)
        log = agent.train(env, 1, reset_options=config.reset_options).rows()[0]
        row = {
            "trial": trial,
            "success": bool(log["success"]),
            "steps": log["steps"],
            "return": log["env_return"],
            "states": log["n_states"],
            "data": log["n_data"],
            "wall_time_s": round(log["wall_time_s"], 6),
        }
        rows.append(row)
        if on_trial is not None:
            on_trial(row)
        done = len(rows)
        if done in config.snapshot_trials:
            agent.save(run_dir / f"model-trial{done}")
        stop = interrupts.requested()
        if done % config.checkpoint_every == 0 or done == config.trials or stop is not None:
            _save_checkpoint(run_dir, agent, rows)
        if stop is not None and done < config.trials:
            raise interrupts.Interrupted(run_dir, done, stop)
    agent.save(run_dir / "model")
    atomic_write_bytes(run_dir / "metrics.csv", metrics_csv(rows))
    plot_run_curves(rows, run_dir / "curves.png", title=f"{config.run_name(seed)}")
    return RunResult(run_dir, rows, agent)

"""`issrl compare`: agents side by side on the same tasks, seeds and trial budgets, in parallel.

Each (task, agent, seed) is one job: build the task and the learner (`contenders`), train for the
budget, and write `{out}/{task}/{agent}/seed{n}.json` atomically the moment it finishes. A rerun
finds the finished files and skips them, so a failed or killed worker loses only the seed it was
running. Jobs run in parallel processes through joblib on this machine, or on a Ray cluster with
`backend="ray"` (one Ray task a job, on a new local Ray instance or the cluster named by
`ray_address` or `RAY_ADDRESS`), so a sweep that outgrows one machine runs unchanged on a cluster;
results come back to this process, which writes any file a remote worker could not.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

import issrl
from issrl.experiments.contenders import TASKS, CompareTask, build_learner, check_agents
from issrl.persistence import read_json, write_json

__all__ = ["BACKENDS", "FORMAT", "SeedResult", "result_path", "run_comparison", "run_seed"]

FORMAT = "issrl.compare.SeedResult/1"
"""Tag of a per-seed result file; a file without it is refused."""

BACKENDS = ("joblib", "ray")


@dataclass(frozen=True)
class SeedResult:
    """One agent's run on one task for one seed: per-trial outcomes and what the run cost."""

    task: str
    agent: str
    seed: int
    size: int
    """States (tabular learners, the paper's learner) or parameters (function approximators)."""
    size_unit: str
    env_steps: int
    wall_time_s: float
    success: np.ndarray
    steps: np.ndarray
    returns: np.ndarray

    @property
    def trials(self) -> int:
        return len(self.success)

    def to_document(self) -> dict[str, Any]:
        return {
            "format": FORMAT, "issrl_version": issrl.__version__, "task": self.task, "agent": self.agent,
            "seed": self.seed, "trials": self.trials, "size": self.size, "size_unit": self.size_unit,
            "env_steps": self.env_steps, "wall_time_s": self.wall_time_s, "success": self.success.astype(int).tolist(),
            "steps": self.steps.tolist(), "returns": self.returns.tolist(),
        }

    @classmethod
    def from_document(cls, document: Any, source: str) -> SeedResult:
        """Parse a result document, naming `source` and the problem when it is malformed."""
        if not isinstance(document, dict) or document.get("format") != FORMAT:
            raise ValueError(f"{source} is not an issrl comparison result (format {FORMAT!r})")
        try:
            result = cls(
                task=str(document["task"]), agent=str(document["agent"]), seed=int(document["seed"]),
                size=int(document["size"]), size_unit=str(document["size_unit"]), env_steps=int(document["env_steps"]),
                wall_time_s=float(document["wall_time_s"]), success=np.array(document["success"], dtype=bool),
                steps=np.array(document["steps"], dtype=np.int64), returns=np.array(document["returns"], dtype=np.float64),
            )
        except (KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"{source} is not a valid comparison result: {exc!r}") from None
        lengths = {len(result.success), len(result.steps), len(result.returns), int(document.get("trials", -1))}
        if len(lengths) != 1:
            raise ValueError(f"{source} is not a valid comparison result: per-trial lists of unequal lengths")
        return result


def result_path(out_dir: str | Path, task: str, agent: str, seed: int) -> Path:
    """Where the result of one (task, agent, seed) lives."""
    return Path(out_dir) / task / agent / f"seed{seed}.json"


def read_result(path: str | Path) -> SeedResult:
    return SeedResult.from_document(read_json(path), str(path))


def run_seed(task_name: str, agent: str, seed: int, trials: int, out_dir: str | Path) -> SeedResult:
    """Run one agent on one task for one seed, or read its finished result.

    An existing result with another trial budget is an error (choose another `out_dir`).
    """
    path = result_path(out_dir, task_name, agent, seed)
    if path.exists():
        result = read_result(path)
        if result.trials != trials:
            raise ValueError(f"{path} holds {result.trials} trials, not {trials}; choose another output folder")
        return result
    task = TASKS[task_name]
    started = time.perf_counter()
    env = task.make_env()
    learner = build_learner(agent, task, env, seed)
    log = learner.train(env, trials)
    env.close()
    result = SeedResult(
        task=task_name, agent=agent, seed=seed, size=int(log.n_states[-1]) if len(log) else 0,
        size_unit=getattr(learner, "size_unit", "states"), env_steps=int(sum(log.steps)),
        wall_time_s=round(time.perf_counter() - started, 3), success=np.array(log.success, dtype=bool),
        steps=np.array(log.steps, dtype=np.int64), returns=np.array(log.env_return, dtype=np.float64),
    )
    write_json(path, result.to_document())
    return result


def _on_joblib(jobs: list[tuple[str, str, int, int]], out_dir: str | Path, n_jobs: int) -> Iterator[SeedResult]:
    import joblib

    parallel = joblib.Parallel(n_jobs=n_jobs, return_as="generator_unordered")
    yield from parallel(joblib.delayed(run_seed)(*job, out_dir) for job in jobs)


def _on_ray(
    jobs: list[tuple[str, str, int, int]], out_dir: str | Path, n_jobs: int, ray_address: str | None
) -> Iterator[SeedResult]:
    """Ray tasks of one CPU each, at most `n_jobs` in flight (-1: as many as the cluster takes)."""
    try:
        import ray
    except ImportError:
        raise ImportError('the ray backend needs Ray: pip install "issrl[ray]"') from None
    started_here = not ray.is_initialized()
    if started_here:
        # None: the cluster named by RAY_ADDRESS, or else a new local instance.
        ray.init(address=ray_address, include_dashboard=False, log_to_driver=False)
    try:
        remote = ray.remote(num_cpus=1)(run_seed)
        limit = len(jobs) if n_jobs < 1 else n_jobs
        waiting, running = list(jobs), []
        while waiting or running:
            while waiting and len(running) < limit:
                running.append(remote.remote(*waiting.pop(0), str(out_dir)))
            finished, running = ray.wait(running, num_returns=1)
            yield ray.get(finished[0])
    finally:
        if started_here:
            ray.shutdown()


def run_comparison(
    tasks: Sequence[str],
    agents: Sequence[str] | None,
    seeds: Sequence[int],
    out_dir: str | Path,
    trials: int | None = None,
    n_jobs: int = -1,
    backend: str = "joblib",
    ray_address: str | None = None,
    on_result: Callable[[SeedResult], None] | None = None,
) -> dict[str, list[SeedResult]]:
    """Run (or reuse) every (task, agent, seed) and return the results by task.

    Args:
        tasks: names in `contenders.TASKS`.
        agents: agent names, each run on every task that offers it; None: every task's own list.
        seeds: the run seeds, the same for every agent.
        out_dir: folder of the per-seed result files.
        trials: budget of every task; None: each task's default.
        n_jobs: parallel jobs (-1: all cores, or all of the Ray cluster's).
        backend: "joblib" (processes on this machine) or "ray".
        ray_address: the Ray cluster to join (None: RAY_ADDRESS, or a new local instance).
        on_result: called in this process with each result as it arrives (progress bars).
    """
    if backend not in BACKENDS:
        raise ValueError(f"backend={backend!r} is not one of {list(BACKENDS)}")
    if trials is not None and (not isinstance(trials, int) or isinstance(trials, bool) or trials < 1):
        raise ValueError(f"trials={trials!r} must be a positive integer")
    if not seeds:
        raise ValueError("seeds must name at least one seed")
    jobs: list[tuple[str, str, int, int]] = []
    for name in tasks:
        if name not in TASKS:
            raise ValueError(f"unknown task {name!r}; known: {list(TASKS)}")
        task: CompareTask = TASKS[name]
        chosen = task.agents if agents is None else tuple(a for a in agents if a in task.agents)
        if agents is not None and not chosen:
            check_agents(task, tuple(agents))
        if "dqn" in chosen:
            from issrl.baselines.dqn import require_sb3

            require_sb3()
        budget = task.trials if trials is None else trials
        jobs += [(name, agent, int(seed), budget) for agent in chosen for seed in seeds]
    results: dict[str, list[SeedResult]] = {name: [] for name in tasks}
    arriving = _on_joblib(jobs, out_dir, n_jobs) if backend == "joblib" else _on_ray(jobs, out_dir, n_jobs, ray_address)
    for result in arriving:
        path = result_path(out_dir, result.task, result.agent, result.seed)
        if not path.exists():  # a cluster worker wrote it on its own machine
            write_json(path, result.to_document())
        results[result.task].append(result)
        if on_result is not None:
            on_result(result)
    order = {(task, agent, seed): i for i, (task, agent, seed, _) in enumerate(jobs)}
    for name in results:
        results[name].sort(key=lambda r: order[(r.task, r.agent, r.seed)])
    return results
